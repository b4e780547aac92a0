// Shared fixtures of the rendering tests: small volumes of every dataset family (and of
// the other attribute types), their representations built once per process, the render
// settings that the comparisons sweep, and an image comparison.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "qs/convert/representation.h"
#include "qs/gen/generate.h"
#include "qs/qs.h"
#include "test_support.h"

namespace qs::test {

// One test volume: a dataset family at a small scale, or a layered volume of test_support.h.
struct RenderCase {
    std::string name;
    Volume volume;
    TransferFunction tf;  // the default one of the volume (attribute table and nodata)
};

// Case names: every family of qs::gen, then "layered_u16" and "layered_u32".
std::vector<std::string> renderCaseNames();

// The name of a test over renderCaseNames(): the case name with '_' for every character
// GoogleTest does not take.
std::string renderCaseTestName(const ::testing::TestParamInfo<std::string>& info);
// The case (built on first use, kept for the process).
const RenderCase& renderCase(const std::string& name);
// The cases whose default build has brick intervals: the families battery, magnetic, noise
// and checker (renderCase), "mixed_u16" (a noise block in a layered u16 volume, more than
// 256 palette entries) and "distinct_u32" (41^3 distinct u32 values). Built on each call.
RenderCase brickRenderCase(const std::string& name);
inline const std::vector<std::string> kBrickCaseNames = {"battery", "magnetic", "noise", "checker", "mixed_u16", "distinct_u32"};
// A representation of the case (built on first use, kept for the process).
const convert::Representation& renderRepresentation(const std::string& caseName, const std::string& repr);

// A settings sweep: the five standard views × both modes, plus variants with layers hidden,
// an opacity override, a clip box, a scaled (display-space) camera, orthographic cameras
// and the eye inside.
struct RenderVariant {
    std::string label;
    RenderSettings settings;
};
std::vector<RenderVariant> renderVariants(const RenderCase& c, uint32_t width = 96, uint32_t height = 64);

struct ImageDiff {
    uint64_t pixels = 0;       // pixels whose colour or depth differ beyond the tolerance
    float maxColour = 0;       // largest colour difference (any channel)
    std::string first;         // where the first one is, for the message
};
// Compares colour (per channel, tolerance `colourTol`) and depth (exactly when
// depthTol is 0; +inf must match +inf). With relativeDepth the depth tolerance is
// depthTol × max(1, depth of b).
ImageDiff compareImages(const Image& a, const Image& b, float colourTol, float depthTol, bool relativeDepth = false);

}  // namespace qs::test
