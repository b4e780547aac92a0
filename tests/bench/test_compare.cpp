// qs bench compare: sizes must match exactly, timings are compared with their spreads.
// Two runs are written as results.json files by hand, so every case is exact.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "qs/bench/harness.h"

namespace qs::bench {
namespace {

struct R {
    const char* metric;
    const char* unit;
    double value, min, max;
};

std::string writeRun(const std::string& name, const std::vector<R>& rows, bool loaded = false,
                     std::vector<uint32_t> dims = {64, 64, 32}, uint32_t samples = 5) {
    const std::string dir = ::testing::TempDir() + "/bench_compare_" + name;
    std::filesystem::create_directories(dir);
    nlohmann::json j;
    j["load"] = {{"loaded", loaded}};
    j["datasets"] = {{{"name", "strata"}, {"dims", dims}}};
    j["rows"] = nlohmann::json::array();
    for (const R& r : rows) {
        nlohmann::json x = {{"dataset", "strata"}, {"representation", "sbr"}, {"metric", r.metric},
                            {"unit", r.unit},      {"value", r.value},        {"samples", samples}};
        if (r.min >= 0) x["min"] = r.min, x["max"] = r.max;
        j["rows"].push_back(x);
    }
    std::ofstream(dir + "/results.json") << j.dump(1);
    return dir;
}

const std::vector<R> kBase = {{"memory_bytes", "bytes", 1000, -1, -1},
                              {"file_bpv", "bpv", 0.5, -1, -1},
                              {"build_s", "s", 1.0, 0.9, 1.1},
                              {"point_random_ns", "ns", 50, 45, 60},
                              {"decode_mvoxel_s", "Mvoxel/s", 100, 90, 110}};

TEST(BenchCompare, SameRunPasses) {
    const std::string a = writeRun("same_a", kBase), b = writeRun("same_b", kBase);
    const Comparison c = compareRuns(a, b).value();
    EXPECT_FALSE(c.failed());
    EXPECT_EQ(c.sizesCompared, 2u);
    EXPECT_EQ(c.timingsCompared, 3u);
    EXPECT_EQ(c.slower, 0u);
    for (const ComparedRow& r : c.rows) EXPECT_DOUBLE_EQ(r.ratio, 1.0) << r.metric;
    EXPECT_NE(comparisonText(c, true).find("same: 0 sizes changed, 0 timings slower"), std::string::npos);
}

TEST(BenchCompare, ASizeChangeFails) {
    std::vector<R> rows = kBase;
    rows[0].value = 1001;
    const Comparison c = compareRuns(writeRun("size_a", kBase), writeRun("size_b", rows)).value();
    EXPECT_TRUE(c.failed());
    EXPECT_EQ(c.sizesChanged, 1u);
    EXPECT_NE(comparisonText(c, false).find("SIZE CHANGED strata/sbr/memory_bytes: 1000 -> 1001"), std::string::npos);
    const auto j = nlohmann::json::parse(comparisonJson(c));
    EXPECT_EQ(j["sizes_changed"], 1);
    EXPECT_EQ(j["failed"], true);
}

TEST(BenchCompare, SlowerOnlyBeyondTheSpreads) {
    // Median 1.2 above A's max 1.1 and min 1.15 above A's median: slower.
    std::vector<R> slow = kBase;
    slow[2] = {"build_s", "s", 1.2, 1.15, 1.3};
    Comparison c = compareRuns(writeRun("slow_a", kBase), writeRun("slow_b", slow)).value();
    EXPECT_TRUE(c.failed());
    EXPECT_EQ(c.slower, 1u);
    EXPECT_NE(comparisonText(c, false).find("SLOWER strata/sbr/build_s: 1 [0.9–1.1] -> 1.2 [1.15–1.3] s (x1.2)"),
              std::string::npos)
        << comparisonText(c, false);
    // The same median with a spread that reaches below A's median: noise, not slower.
    std::vector<R> noisy = kBase;
    noisy[2] = {"build_s", "s", 1.2, 0.95, 1.3};
    c = compareRuns(writeRun("noisy_a", kBase), writeRun("noisy_b", noisy)).value();
    EXPECT_FALSE(c.failed());
    // A tolerance of 10 %: 1.2 is within 1.1 × 1.1.
    CompareOptions o;
    o.tolerance = 0.1;
    c = compareRuns(writeRun("tol_a", kBase), writeRun("tol_b", slow), o).value();
    EXPECT_FALSE(c.failed());
    // Faster never fails; a higher-is-better unit is listed but not judged.
    std::vector<R> fast = kBase;
    fast[2] = {"build_s", "s", 0.5, 0.45, 0.55};
    fast[4] = {"decode_mvoxel_s", "Mvoxel/s", 10, 9, 11};
    c = compareRuns(writeRun("fast_a", kBase), writeRun("fast_b", fast)).value();
    EXPECT_FALSE(c.failed());
    EXPECT_EQ(c.faster, 1u);
}

TEST(BenchCompare, SingleSamplesAreNotJudged) {
    std::vector<R> slow = kBase;
    slow[2] = {"build_s", "s", 2.0, 2.0, 2.0};
    const Comparison c =
        compareRuns(writeRun("one_a", kBase, false, {64, 64, 32}, 1), writeRun("one_b", slow, false, {64, 64, 32}, 1)).value();
    EXPECT_FALSE(c.failed());
    EXPECT_EQ(c.timingsCompared, 3u);
}

TEST(BenchCompare, OtherDimsAreAnotherDataset) {
    const Comparison c = compareRuns(writeRun("dims_a", kBase), writeRun("dims_b", kBase, false, {128, 128, 64})).value();
    EXPECT_TRUE(c.failed());
    EXPECT_EQ(c.sizesChanged, 1u);
    EXPECT_TRUE(c.rows.empty());
    EXPECT_NE(comparisonText(c, false).find("DATASET CHANGED (other dims, its rows not compared) strata: 64x64x32 -> 128x128x64"),
              std::string::npos);
}

TEST(BenchCompare, LoadedRunsAndMissingRowsAreReported) {
    std::vector<R> fewer(kBase.begin(), kBase.end() - 1);
    const Comparison c = compareRuns(writeRun("load_a", kBase), writeRun("load_b", fewer, true)).value();
    EXPECT_TRUE(c.bLoaded);
    EXPECT_FALSE(c.aLoaded);
    ASSERT_EQ(c.onlyA.size(), 1u);
    EXPECT_EQ(c.onlyA[0], "strata/sbr/decode_mvoxel_s");
    EXPECT_NE(comparisonText(c, false).find("LOADED"), std::string::npos);
}

TEST(BenchCompare, BadInputIsAnError) {
    const std::string a = writeRun("bad_a", kBase);
    EXPECT_EQ(compareRuns(a, ::testing::TempDir() + "/no_such_run").status().code(), ErrorCode::kIoError);
    const std::string dir = ::testing::TempDir() + "/bench_compare_garbage";
    std::filesystem::create_directories(dir);
    std::ofstream(dir + "/results.json") << "{ not json";
    EXPECT_EQ(compareRuns(a, dir).status().code(), ErrorCode::kParseError);
    std::ofstream(dir + "/results.json") << R"({"rows": [{"dataset": 1}]})";
    EXPECT_EQ(compareRuns(a, dir).status().code(), ErrorCode::kCorrupt);
}

}  // namespace
}  // namespace qs::bench
