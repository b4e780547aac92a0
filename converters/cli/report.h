// qs — printing build statistics and file breakdowns (text and JSON).
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "qs/qs.h"

namespace qs::cli {

std::string formatBpv(uint64_t bytes, uint64_t voxels);
void printBuildStats(std::ostream& os, const BuildStats& st);
nlohmann::json buildStatsJson(const BuildStats& st);

// The paper's Table 2: tree + attributes, heightfields raw vs compressed (with the block
// codec's header share), mipmaps, total; bytes and % of the total. fileBytes (0: not
// known) adds the file's size with its header, directory, alignment and optional
// descriptive sections.
void printSizeBreakdown(std::ostream& os, const SizeBreakdown& b, uint64_t fileBytes, uint64_t voxels);
nlohmann::json sizeBreakdownJson(const SizeBreakdown& b);

}  // namespace qs::cli
