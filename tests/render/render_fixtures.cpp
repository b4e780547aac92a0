#include "render_fixtures.h"

#include <cctype>
#include <mutex>
#include <random>

namespace qs::test {

namespace {

// About 64 columns along the longer side: every family renders in milliseconds.
gen::GenParams smallParams(const std::string& family) {
    gen::GenParams p;
    p.family = family;
    const gen::FamilyInfo info = gen::familyInfo(family).value();
    p.scale = 64.0 / double(std::max(info.dims.w, info.dims.h));
    p.seed = 3;
    return p;
}

RenderCase makeCase(const std::string& name) {
    RenderCase c;
    c.name = name;
    if (name == "layered_u16" || name == "layered_u32") {
        LayeredParams p;
        p.dims = {41, 29, 37};
        p.type = name == "layered_u16" ? AttrType::kU16 : AttrType::kU32;
        p.seed = 11;
        c.volume = makeLayered(p);
        c.volume.setNodata(0);
        c.tf = TransferFunction::fromAttributes({}, 0);
        return c;
    }
    const gen::GenParams p = smallParams(name);
    c.volume = gen::generate(p).value();
    const gen::FamilyInfo info = gen::familyInfo(name).value();
    c.tf = TransferFunction::fromAttributes(info.attributes, info.nodata);
    return c;
}

std::mutex gMutex;

}  // namespace

std::vector<std::string> renderCaseNames() {
    std::vector<std::string> names = gen::familyNames();
    names.push_back("layered_u16");
    names.push_back("layered_u32");
    return names;
}

const RenderCase& renderCase(const std::string& name) {
    static std::map<std::string, std::unique_ptr<RenderCase>> cache;
    std::lock_guard<std::mutex> lock(gMutex);
    auto& slot = cache[name];
    if (!slot) slot = std::make_unique<RenderCase>(makeCase(name));
    return *slot;
}

RenderCase brickRenderCase(const std::string& name) {
    if (name != "mixed_u16" && name != "distinct_u32") return renderCase(name);
    RenderCase c;
    c.name = name;
    std::mt19937 rng(7);
    if (name == "mixed_u16") {
        LayeredParams p;
        p.dims = {45, 33, 29};
        p.type = AttrType::kU16;
        p.seed = 13;
        c.volume = makeLayered(p);
        for (uint32_t z = 4; z < 26; ++z)
            for (uint32_t y = 2; y < 22; ++y)
                for (uint32_t x = 0; x < 28; ++x) c.volume.set((uint64_t(z) * p.dims.h + y) * p.dims.w + x, 100 + rng() % 400);
    } else {
        const Dims d{41, 41, 41};
        c.volume = Volume::create({d, AttrType::kU32, std::nullopt}).value();
        std::vector<uint32_t> values(size_t(d.voxels()));
        for (size_t i = 0; i < values.size(); ++i) values[i] = uint32_t(3 * i + 1);
        std::shuffle(values.begin(), values.end(), rng);
        for (size_t i = 0; i < values.size(); ++i) c.volume.set(i, values[i]);
    }
    c.tf = TransferFunction::fromAttributes({}, std::nullopt);
    return c;
}

const convert::Representation& renderRepresentation(const std::string& caseName, const std::string& repr) {
    const RenderCase& c = renderCase(caseName);
    static std::map<std::string, std::unique_ptr<convert::Representation>> cache;
    std::lock_guard<std::mutex> lock(gMutex);
    auto& slot = cache[caseName + "/" + repr];
    if (!slot) {
        slot = convert::makeRepresentation(repr).value();
        const Status s = slot->build(c.volume);
        EXPECT_TRUE(s) << s.message();
    }
    return *slot;
}

std::vector<RenderVariant> renderVariants(const RenderCase& c, uint32_t width, uint32_t height) {
    const Dims d = c.volume.dims();
    std::vector<RenderVariant> out;
    RenderSettings base;
    base.width = width;
    base.height = height;
    base.tf = c.tf;
    base.threads = 1;
    for (uint32_t v = 0; v < kStandardViewCount; ++v)
        for (RenderMode m : {RenderMode::kSurface, RenderMode::kComposite}) {
            RenderSettings s = base;
            s.camera = standardView(d, v).value();
            s.mode = m;
            out.push_back({"view " + std::to_string(v) + " " + renderModeName(m), s});
        }
    // Hide every second shown value: the surfaces behind them appear.
    TransferFunction hidden = c.tf;
    std::vector<uint32_t> values;
    for (uint64_t i = 0; i < d.voxels(); i += 7) values.push_back(c.volume.view().at(i));
    std::sort(values.begin(), values.end());
    values.erase(std::unique(values.begin(), values.end()), values.end());
    uint32_t shown = 0;
    for (uint32_t v : values)
        if (c.tf.lookup(v).shown() && (shown++ % 2 == 0)) hidden.hide(v);
    // Opaque and nearly transparent values next to each other in composite mode.
    TransferFunction opacities = c.tf;
    for (size_t i = 0; i < values.size(); ++i) EXPECT_TRUE(opacities.setOpacity(values[i], i % 3 == 0 ? 1.0f : 0.01f * float(i % 3)));
    const Box clip{d.w / 5, d.h / 4, d.d / 6, d.w - d.w / 7, d.h - d.h / 5 > d.h / 4 ? d.h - d.h / 5 : d.h, d.d - d.d / 4};
    for (uint32_t v : {0u, 4u})
        for (RenderMode m : {RenderMode::kSurface, RenderMode::kComposite}) {
            RenderSettings s = base;
            s.camera = standardView(d, v).value();
            s.mode = m;
            s.tf = hidden;
            out.push_back({"view " + std::to_string(v) + " " + renderModeName(m) + " hidden", s});
            s.tf = c.tf;
            s.clip = clip;
            s.background = {0.2f, 0.3f, 0.4f, 1.0f};
            out.push_back({"view " + std::to_string(v) + " " + renderModeName(m) + " clipped", s});
            s.clip.reset();
            s.tf = opacities;
            out.push_back({"view " + std::to_string(v) + " " + renderModeName(m) + " opacities", s});
        }
    // Real proportions with a vertical exaggeration: a display-space camera whose frame is
    // neither orthonormal nor of unit length in voxel space.
    for (RenderMode m : {RenderMode::kSurface, RenderMode::kComposite}) {
        RenderSettings s = base;
        s.camera = orbitCamera(d, {1.0, 1.5, 4.0}, 35, 30, 1.0);
        s.mode = m;
        out.push_back({std::string("view 0 ") + renderModeName(m) + " scaled 1,1.5,4", s});
    }
    // Orthographic: parallel rays from the plane through the eye, a standard view and an
    // exaggerated one.
    for (RenderMode m : {RenderMode::kSurface, RenderMode::kComposite}) {
        RenderSettings s = base;
        s.camera = orthographicCamera(standardView(d, 1).value());
        s.mode = m;
        out.push_back({std::string("view 1 ") + renderModeName(m) + " orthographic", s});
    }
    {
        RenderSettings s = base;
        s.camera = orthographicCamera(orbitCamera(d, {1.0, 1.5, 4.0}, 35, 30, 1.0));
        out.push_back({"view 0 surface scaled 1,1.5,4 orthographic", s});
    }
    // The eye inside the volume, looking along a diagonal.
    RenderSettings inside = base;
    inside.camera.eye = {d.w * 0.3 + 0.37, d.h * 0.4 + 0.21, d.d * 0.7 + 0.13};
    inside.camera.target = {double(d.w), double(d.h), 0.0};
    inside.camera.fovY = 70;
    for (RenderMode m : {RenderMode::kSurface, RenderMode::kComposite}) {
        inside.mode = m;
        out.push_back({std::string("inside ") + renderModeName(m), inside});
    }
    return out;
}

std::string renderCaseTestName(const ::testing::TestParamInfo<std::string>& info) {
    std::string n = info.param;
    for (char& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    return n;
}

ImageDiff compareImages(const Image& a, const Image& b, float colourTol, float depthTol, bool relativeDepth) {
    ImageDiff r;
    if (a.width != b.width || a.height != b.height) {
        r.pixels = UINT64_MAX;
        r.first = "sizes differ";
        return r;
    }
    for (uint32_t y = 0; y < a.height; ++y)
        for (uint32_t x = 0; x < a.width; ++x) {
            float worst = 0;
            for (int c = 0; c < 4; ++c) worst = std::max(worst, std::fabs(a.pixel(x, y)[c] - b.pixel(x, y)[c]));
            const float da = a.depthAt(x, y), db = b.depthAt(x, y);
            const float tol = relativeDepth ? depthTol * std::max(1.0f, db) : depthTol;
            const bool depthOk = (std::isinf(da) && std::isinf(db)) || std::fabs(da - db) <= tol;
            r.maxColour = std::max(r.maxColour, worst);
            if (worst > colourTol || !depthOk) {
                if (!r.pixels)
                    r.first = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + "): rgba " +
                              std::to_string(a.pixel(x, y)[0]) + "," + std::to_string(a.pixel(x, y)[1]) + "," +
                              std::to_string(a.pixel(x, y)[2]) + "," + std::to_string(a.pixel(x, y)[3]) + " vs " +
                              std::to_string(b.pixel(x, y)[0]) + "," + std::to_string(b.pixel(x, y)[1]) + "," +
                              std::to_string(b.pixel(x, y)[2]) + "," + std::to_string(b.pixel(x, y)[3]) + ", depth " +
                              std::to_string(da) + " vs " + std::to_string(db);
                ++r.pixels;
            }
        }
    return r;
}

}  // namespace qs::test
