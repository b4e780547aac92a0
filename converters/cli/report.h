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

}  // namespace qs::cli
