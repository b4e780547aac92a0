// Files of several variables (format-spec §15.2, feature Variables): qs::Dataset on its
// way into and out of a .qs file. The container and the trees are read by container.cpp,
// the VARS section is coded in sections.cpp.
#include "qs/dataset.h"

#include <algorithm>

#include "container.h"

namespace qs {

using namespace io_detail;

const Variable* Dataset::find(std::string_view name) const {
    for (const Variable& v : variables)
        if (v.name == name) return &v;
    return nullptr;
}

std::string Dataset::names() const {
    std::string out;
    for (const Variable& v : variables) out += (out.empty() ? "" : ", ") + (v.name.empty() ? "(unnamed)" : v.name);
    return out;
}

Expected<size_t> Dataset::indexOf(std::string_view name) const {
    for (size_t i = 0; i < variables.size(); ++i)
        if (variables[i].name == name) return i;
    return Status(ErrorCode::kNotFound, "no variable '" + std::string(name) + "' (the variables are " + names() + ")");
}

namespace {

VariableInfo infoOf(const Variable& v) {
    VariableInfo i;
    i.name = v.name;
    i.units = v.units;
    i.type = v.data.type();
    i.nodata = v.data.nodata();
    i.scaleFactor = v.scaleFactor;
    i.addOffset = v.addOffset;
    return i;
}

}  // namespace

Status checkDataset(const Dataset& ds) {
    auto bad = [](const std::string& m) { return Status(ErrorCode::kInvalidArgument, m); };
    if (ds.variables.empty()) return bad("a dataset without variables");
    if (ds.variables.size() > kMaxVariables)
        return bad(std::to_string(ds.variables.size()) + " variables (at most " + std::to_string(kMaxVariables) + ")");
    const Dims d0 = ds.variables[0].data.dims();
    for (size_t k = 0; k < ds.variables.size(); ++k) {
        const Variable& v = ds.variables[k];
        const std::string who = "variable '" + v.name + "': ";
        if (ds.variables.size() > 1) QS_RETURN_IF_ERROR(checkVariableInfo(infoOf(v)));
        for (size_t j = 0; j < k; ++j)
            if (ds.variables[j].name == v.name) return bad("two variables are named '" + v.name + "'");
        const Dims d = v.data.dims();
        if (d.w != d0.w || d.h != d0.h || d.d != d0.d)
            return bad(who + "dimensions " + std::to_string(d.w) + "x" + std::to_string(d.h) + "x" + std::to_string(d.d) +
                       " differ from those of '" + ds.variables[0].name + "' (" + std::to_string(d0.w) + "x" +
                       std::to_string(d0.h) + "x" + std::to_string(d0.d) + "): the variables of a file share one grid");
        if (Status s = checkWritable(v.data); !s) return s.withContext(who);
        if (v.data.sections().nodes.empty() || v.data.sections().heightfields.empty())
            return bad(who + "an empty QuadStack");
    }
    if (ds.georef) QS_RETURN_IF_ERROR(checkGeoref(*ds.georef));
    return Status::ok();
}

Expected<std::vector<uint8_t>> serialize(const Dataset& ds, const WriteOptions& options) {
    QS_RETURN_IF_ERROR(checkDataset(ds));
    if (ds.variables.size() == 1) {
        // The single-variable file, byte for byte.
        QuadStack q = ds.variables[0].data;
        q.setGeoref(ds.georef);
        q.setMetadata(ds.metadata);
        return serialize(q, options);
    }
    // Variable 0's trees first (where a single-variable reader looks), FEAT, VARS, the other
    // variables' trees in order, then their optional sections, then the shared ones.
    uint64_t features = kFeatureVariables;
    std::vector<VariableInfo> infos;
    for (const Variable& v : ds.variables) {
        features |= requiredFeatures(v.data);
        infos.push_back(infoOf(v));
    }
    std::vector<PendingSection> sections;
    std::vector<const QuadStack*> trees;
    for (const Variable& v : ds.variables) trees.push_back(&v.data);
    encodeTreeSections(ds.variables[0].data, 0, sections);
    sections.push_back(encodeFeatures(features));
    sections.push_back({kSectionVariables, kSectionFlagRequired, encodeVariables(infos)});
    for (uint32_t k = 1; k < ds.variables.size(); ++k) encodeTreeSections(ds.variables[k].data, k, sections);
    for (uint32_t k = 0; k < ds.variables.size(); ++k) encodeTreeOptional(ds.variables[k].data, k, options, sections);
    QS_RETURN_IF_ERROR(encodeShared(ds.georef, ds.metadata, options, sections));
    QS_RETURN_IF_ERROR(compactSections(trees, options, sections, features));
    for (PendingSection& s : sections)
        if (s.id == kSectionFeatures) s = encodeFeatures(features);
    if (sections.size() > 1024)
        return Status(ErrorCode::kInvalidArgument, std::to_string(sections.size()) + " sections (a file holds at most 1024)");
    const QuadStack& q0 = ds.variables[0].data;
    return assemble(q0.dims(), q0.type(), q0.nodata(), kFormatMinorFeatures, sections);
}

Status writeFile(const Dataset& ds, const std::string& path, const WriteOptions& options) {
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, serialize(ds, options));
    return writeFileAtomic(path, bytes).withContext("writing '" + path + "': ");
}

namespace {

Expected<Dataset> parseDataset(std::span<const uint8_t> file, const ReadOptions& opt, FileInfo* info,
                               std::shared_ptr<const void> backing) {
    QS_ASSIGN_OR_RETURN(Container c, parseContainer(file, opt));
    QS_ASSIGN_OR_RETURN(std::vector<QuadStack> trees, loadVariables(c, opt, c.owned ? c.owned : backing));
    const uint32_t count = uint32_t(trees.size());
    Dataset ds;
    ds.georef = trees[0].georef();
    ds.metadata = trees[0].metadata();
    for (uint32_t v = 0; v < count; ++v) {
        Variable var;
        if (!c.info.variables.empty()) {
            const VariableInfo& vi = c.info.variables[v];
            var.name = vi.name;
            var.units = vi.units;
            var.scaleFactor = vi.scaleFactor;
            var.addOffset = vi.addOffset;
        }
        var.data = std::move(trees[v]);
        ds.variables.push_back(std::move(var));
    }
    if (info) {
        *info = std::move(c.info);
        if (!c.stored.empty()) info->sections = std::move(c.stored);
    }
    return ds;
}

}  // namespace

Expected<Dataset> readDataset(const std::string& path, const ReadOptions& options, FileInfo* info) {
    QS_ASSIGN_OR_RETURN(FileBytes f, loadFile(path, options));
    auto ds = parseDataset(f.bytes, options, info, f.backing);
    if (!ds) return ds.status().withContext("'" + path + "': ");
    return ds;
}

Expected<Dataset> readDatasetMemory(std::span<const uint8_t> bytes, const ReadOptions& options, FileInfo* info,
                                    std::shared_ptr<const void> keepAlive) {
    FileBytes f = alignedBytes(bytes, std::move(keepAlive));
    return parseDataset(f.bytes, options, info, std::move(f.backing));
}

Status validateDataset(const Dataset& ds, unsigned threads, uint64_t maxWorkPerByte) {
    for (const Variable& v : ds.variables) {
        const std::string who = ds.variables.size() > 1 ? "variable '" + v.name + "': " : std::string();
        QS_RETURN_IF_ERROR(validateTree(v.data, who, threads, maxWorkPerByte));
    }
    return Status::ok();
}

}  // namespace qs
