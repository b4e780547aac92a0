# format-spec: the normative specification, its test vectors, the vector tool and the
# independent reference decoder.
add_subdirectory(tools)
add_subdirectory(reference-decoder)
