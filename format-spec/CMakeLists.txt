# format-spec
