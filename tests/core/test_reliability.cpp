// Reliability of libqs on hostile input and interrupted writes: the regular-file check,
// the atomic write (mode, owner, links, signals, stale temporary files), the field checks
// shared by the reader and the writer, the bounded invariant check and 64-bit halves.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

#include "qs/qs.h"
#include "test_support.h"

namespace qs {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test, removed afterwards.
class Scratch {
public:
    Scratch() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        mDir = fs::temp_directory_path() /
               ("qs_rel_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    ~Scratch() {
        std::error_code ec;
        fs::remove_all(mDir, ec);
    }
    std::string path(const std::string& name) const { return (mDir / name).string(); }
    // Names in the folder that look like temporary files of an atomic write.
    std::vector<std::string> temps() const {
        std::vector<std::string> out;
        for (const auto& e : fs::directory_iterator(mDir))
            if (e.path().filename().string().find(".tmp.") != std::string::npos) out.push_back(e.path().filename());
        return out;
    }

private:
    fs::path mDir;
};

std::string readText(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

Status writeText(const std::string& path, const std::string& text) {
    return writeFileAtomic(path, std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

QuadStack smallQuadStack() {
    test::LayeredParams p;
    p.dims = {16, 12, 10};
    return buildQuadStack(test::makeLayered(p).view()).value();
}

// --- regular files only ---------------------------------------------------------------

TEST(RegularFile, FifoIsRefusedWithoutBlocking) {
    Scratch s;
    const std::string fifo = s.path("f.qs");
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const auto t0 = std::chrono::steady_clock::now();
    auto q = readFile(fifo);
    ASSERT_FALSE(q);
    EXPECT_EQ(q.status().code(), ErrorCode::kIoError);
    EXPECT_NE(q.status().message().find("FIFO"), std::string::npos) << q.status().message();
    Status c = checkRegularFile(fifo, "input");
    EXPECT_FALSE(c);
    EXPECT_NE(c.message().find("input '" + fifo + "' is a FIFO"), std::string::npos) << c.message();
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
}

TEST(RegularFile, FolderIsRefused) {
    Scratch s;
    auto q = readFile(s.path(""));
    ASSERT_FALSE(q);
    EXPECT_EQ(q.status().code(), ErrorCode::kIoError);
}

TEST(RegularFile, ReadIntoMemoryInsteadOfMapping) {
    Scratch s;
    const QuadStack q = smallQuadStack();
    ASSERT_TRUE(writeFile(q, s.path("a.qs")));
    ReadOptions ro;
    ro.mapFile = false;
    auto back = readFile(s.path("a.qs"), ro);
    ASSERT_TRUE(back) << back.status().toString();
    // Truncating the file now cannot fault a query: the bytes were read, not mapped.
    ASSERT_EQ(::truncate(s.path("a.qs").c_str(), 0), 0);
    EXPECT_EQ(back->decode(1).value(), q.decode(1).value());
}

// --- the atomic write -------------------------------------------------------------------

TEST(AtomicWrite, KeepsTheModeOfTheFileItReplaces) {
    Scratch s;
    const std::string p = s.path("a.qs");
    ASSERT_TRUE(writeText(p, "old"));
    ASSERT_EQ(::chmod(p.c_str(), 0600), 0);
    ASSERT_TRUE(writeText(p, "new"));
    struct stat st;
    ASSERT_EQ(::stat(p.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0600u);
    EXPECT_EQ(readText(p), "new");
    ASSERT_EQ(::chmod(p.c_str(), 0640), 0);
    ASSERT_TRUE(writeFile(smallQuadStack(), p));
    ASSERT_EQ(::stat(p.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0640u);
}

TEST(AtomicWrite, NewFileGetsTheUmask) {
    Scratch s;
    const mode_t old = ::umask(027);
    const Status w = writeText(s.path("n.txt"), "x");
    ::umask(old);
    ASSERT_TRUE(w);
    struct stat st;
    ASSERT_EQ(::stat(s.path("n.txt").c_str(), &st), 0);
    // The umask is read once per process: 0666 minus whatever it was then.
    EXPECT_EQ(st.st_mode & 0111, 0u);
    EXPECT_NE(st.st_mode & 0600, 0u);
}

TEST(AtomicWrite, KeepsOwnerAndGroupWhenRoot) {
    if (::geteuid() != 0) GTEST_SKIP() << "needs root to give a file to another user";
    Scratch s;
    const std::string p = s.path("owned.qs");
    ASSERT_TRUE(writeText(p, "old"));
    ASSERT_EQ(::chown(p.c_str(), 12345, 23456), 0);
    ASSERT_EQ(::chmod(p.c_str(), 0600), 0);
    ASSERT_TRUE(writeText(p, "new"));
    struct stat st;
    ASSERT_EQ(::stat(p.c_str(), &st), 0);
    EXPECT_EQ(st.st_uid, 12345u);
    EXPECT_EQ(st.st_gid, 23456u);
    EXPECT_EQ(st.st_mode & 07777, 0600u);  // not world-readable
}

TEST(AtomicWrite, FollowsSymlinksToTheTarget) {
    Scratch s;
    fs::create_directories(s.path("real"));
    const std::string target = s.path("real/t.qs"), link = s.path("link.qs"), link2 = s.path("link2.qs");
    ASSERT_TRUE(writeText(target, "old"));
    fs::create_symlink("real/t.qs", link);  // relative to the link's folder
    fs::create_symlink(link, link2);        // a link to a link
    ASSERT_TRUE(writeText(link2, "new"));
    EXPECT_TRUE(fs::is_symlink(link));
    EXPECT_TRUE(fs::is_symlink(link2));
    EXPECT_EQ(readText(target), "new");
    EXPECT_TRUE(s.temps().empty());
    // A dangling link: the file it names is created.
    fs::create_symlink("real/created.qs", s.path("dangling.qs"));
    ASSERT_TRUE(writeText(s.path("dangling.qs"), "made"));
    EXPECT_EQ(readText(s.path("real/created.qs")), "made");
    EXPECT_TRUE(fs::is_symlink(s.path("dangling.qs")));
}

TEST(AtomicWrite, HardLinksKeepTheOldContents) {
    // Documented (qs/atomic_file.h): a rename gives the path a new inode.
    Scratch s;
    ASSERT_TRUE(writeText(s.path("a"), "old"));
    fs::create_hard_link(s.path("a"), s.path("b"));
    ASSERT_TRUE(writeText(s.path("a"), "new"));
    EXPECT_EQ(readText(s.path("a")), "new");
    EXPECT_EQ(readText(s.path("b")), "old");
}

TEST(AtomicWrite, RefusesFoldersAndFifos) {
    Scratch s;
    fs::create_directories(s.path("dir.qs"));
    EXPECT_FALSE(writeText(s.path("dir.qs"), "x"));
    ASSERT_EQ(::mkfifo(s.path("p.qs").c_str(), 0600), 0);
    const Status w = writeText(s.path("p.qs"), "x");
    EXPECT_FALSE(w);
    EXPECT_NE(w.message().find("not a regular file"), std::string::npos) << w.message();
    struct stat st;
    ASSERT_EQ(::lstat(s.path("p.qs").c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode));
    EXPECT_TRUE(s.temps().empty());
}

TEST(AtomicWrite, RemovesStaleTemporaryFilesOfItsTarget) {
    Scratch s;
    auto make = [&](const std::string& name, int ageSeconds) {
        std::ofstream(s.path(name)) << "leftover";
        const auto t = fs::file_time_type::clock::now() - std::chrono::seconds(ageSeconds);
        fs::last_write_time(s.path(name), t);
    };
    make(".out.qs.tmp.AbC123", 7200);   // stale: removed
    make(".out.qs.tmp.XyZ789", 60);     // recent: another writer may own it
    make(".other.qs.tmp.AbC123", 7200); // another target's
    make(".out.qs.tmp.toolong1", 7200); // not the pattern
    ASSERT_TRUE(writeText(s.path("out.qs"), "x"));
    EXPECT_FALSE(fs::exists(s.path(".out.qs.tmp.AbC123")));
    EXPECT_TRUE(fs::exists(s.path(".out.qs.tmp.XyZ789")));
    EXPECT_TRUE(fs::exists(s.path(".other.qs.tmp.AbC123")));
    EXPECT_TRUE(fs::exists(s.path(".out.qs.tmp.toolong1")));
}

TEST(AtomicWrite, UncommittedFileIsRemoved) {
    Scratch s;
    {
        auto f = AtomicFile::create(s.path("x.nc"), ".nc");
        ASSERT_TRUE(f) << f.status().toString();
        EXPECT_TRUE(f->path().ends_with(".nc"));
        ASSERT_TRUE(f->write(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>("abc"), 3)));
        EXPECT_EQ(s.temps().size(), 1u);
    }
    EXPECT_TRUE(s.temps().empty());
    EXPECT_FALSE(fs::exists(s.path("x.nc")));
}

// A child writes into an AtomicFile and waits; the parent signals it. The child must die
// of the signal (so a shell reports 128 + signal) with its temporary file removed.
void expectSignalCleansUp(int sig) {
    Scratch s;
    int pipeFd[2];
    ASSERT_EQ(::pipe(pipeFd), 0);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        ::close(pipeFd[0]);
        auto f = AtomicFile::create(s.path("big.qs"));
        if (!f) ::_exit(3);
        std::vector<uint8_t> bytes(1 << 20, 7);
        if (!f->write(bytes)) ::_exit(4);
        const char ready = 1;
        if (::write(pipeFd[1], &ready, 1) != 1) ::_exit(5);
        for (;;) ::pause();
    }
    ::close(pipeFd[1]);
    char ready = 0;
    ASSERT_EQ(::read(pipeFd[0], &ready, 1), 1);
    ::close(pipeFd[0]);
    EXPECT_EQ(s.temps().size(), 1u);
    ASSERT_EQ(::kill(pid, sig), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit status " << status;
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_TRUE(s.temps().empty());
    EXPECT_FALSE(fs::exists(s.path("big.qs")));
}

TEST(AtomicWrite, SigtermRemovesTheTemporaryFile) { expectSignalCleansUp(SIGTERM); }
TEST(AtomicWrite, SigintRemovesTheTemporaryFile) { expectSignalCleansUp(SIGINT); }

// --- one validation for the reader and the writer -------------------------------------

TEST(WriterChecks, NodataThatDoesNotFitIsRefused) {
    EXPECT_TRUE(checkNodata(255u, AttrType::kU8));
    EXPECT_TRUE(checkNodata(std::nullopt, AttrType::kU8));
    const Status s = checkNodata(300u, AttrType::kU8);
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(s.message().find("nodata value 300 does not fit the attribute type u8"), std::string::npos);
}

TEST(WriterChecks, SerializeRefusesWhatTheReaderRejects) {
    Scratch s;
    QuadStack q = smallQuadStack();
    AttributeTable t;
    t.set({300, "x", {1, 2, 3, 4}, {}});
    q.setAttributes(t);
    auto bytes = serialize(q);
    ASSERT_FALSE(bytes);
    EXPECT_NE(bytes.status().message().find("attribute value 300 does not fit"), std::string::npos)
        << bytes.status().message();
    EXPECT_FALSE(writeFile(q, s.path("a.qs")));
    EXPECT_FALSE(fs::exists(s.path("a.qs")));
    EXPECT_TRUE(s.temps().empty());

    q.setAttributes({});
    for (double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
        Georeference g = Georeference::fromOriginSpacing({bad, 0, 0}, {1, 1, 1});
        q.setGeoref(g);
        auto b = serialize(q);
        ASSERT_FALSE(b);
        EXPECT_NE(b.status().message().find("Voxel_To_Crs has a non-finite entry"), std::string::npos)
            << b.status().message();
    }
    q.setGeoref(Georeference::fromOriginSpacing({1, 2, 3}, {1, 1, 1}));
    auto ok = serialize(q);
    ASSERT_TRUE(ok) << ok.status().toString();
    EXPECT_TRUE(readMemory(*ok));
}

TEST(WriterChecks, GeorefLastRow) {
    Georeference g;
    g.voxelToCrs[15] = 2;
    EXPECT_FALSE(checkGeoref(g));
    EXPECT_TRUE(checkGeoref(Georeference{}));
}

// --- bounded full validation ----------------------------------------------------------

// One root leaf over a plane of 2^36 columns whose top is inline or a constant record:
// checked per rectangle, not per column.
QuadStack hugeUniform(bool constantRecord) {
    const uint32_t d = 1u << 26;
    std::vector<layout::HeightfieldRecord> hf;
    uint32_t top = layout::kInlineTop | d;
    if (constantRecord) {
        hf.push_back({uint8_t(layout::HfCodec::kConstant), 0, 0, 0, d, 0});
        top = 0;
    }
    hf.push_back({0, 0, 0, 0, 0, 0});
    return QuadStack::fromArrays({{1u << 18, 1u << 18, d}, AttrType::kU8, std::nullopt}, {{0, 0}, {0, 1}},
                                 {{0, top}}, std::move(hf), {}, {7});
}

TEST(BoundedValidation, UniformHugePlaneIsCheckedPerRectangle) {
    for (bool constant : {false, true}) {
        const QuadStack q = hugeUniform(constant);
        ASSERT_TRUE(validateStructure(q));
        const auto t0 = std::chrono::steady_clock::now();
        EXPECT_TRUE(validateInvariant(q, 1)) << validateInvariant(q, 1).toString();
        EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(2));
    }
    // A wrong inline top is still found, and named for the whole rectangle.
    QuadStack bad = QuadStack::fromArrays({{1u << 18, 1u << 18, 100}, AttrType::kU8, std::nullopt}, {{0, 0}, {0, 1}},
                                          {{0, layout::kInlineTop | 99}}, {{0, 0, 0, 0, 0, 0}}, {}, {7});
    const Status s = validateInvariant(bad, 1);
    EXPECT_EQ(s.code(), ErrorCode::kInvariantViolation);
    EXPECT_NE(s.message().find("columns (0, 0) to (262143, 262143)"), std::string::npos) << s.message();
}

TEST(BoundedValidation, PerColumnWorkIsLimitedByTheFileSize) {
    // Heightfield tops vary per column: the check is per column, within the budget.
    test::LayeredParams p;
    p.dims = {64, 48, 20};
    const QuadStack q = buildQuadStack(test::makeLayered(p).view()).value();
    EXPECT_TRUE(validateInvariant(q, 1));
    EXPECT_TRUE(validateInvariant(q, 1, 1, 64 * 48));
    const Status s = validateInvariant(q, 1, 0, 10);
    EXPECT_EQ(s.code(), ErrorCode::kLimitExceeded);
    EXPECT_NE(s.message().find("raise the work limit"), std::string::npos) << s.message();
}

TEST(BoundedValidation, SameVerdictAsBeforeOnInvalidFiles) {
    // Every kind of per-column defect in the vectors is still reported (test_vectors runs
    // all of them); here: a layered build passes with both walks on many seeds.
    test::LayeredParams p;
    p.dims = {23, 17, 15};
    for (uint64_t seed = 1; seed <= 10; ++seed) {
        p.seed = seed;
        const QuadStack q = buildQuadStack(test::makeLayered(p).view()).value();
        EXPECT_TRUE(validateInvariant(q, 2)) << seed;
    }
}

// --- 64-bit halves --------------------------------------------------------------------

TEST(Halves, WidthTwoToThe32MinusOne) {
    const layout::Rect r{0, 0, 0xFFFFFFFFu, 1};
    ASSERT_EQ(layout::childCount(r), 2u);
    const layout::Rect lo = layout::childRect(r, 0), hi = layout::childRect(r, 1);
    EXPECT_EQ(lo.w, 0x80000000u);  // ceil((2^32 - 1) / 2) = 2^31
    EXPECT_EQ(hi.x0, 0x80000000u);
    EXPECT_EQ(hi.w, 0x7FFFFFFFu);
    EXPECT_EQ(layout::childIndexOf(r, 0x7FFFFFFFu, 0), 0u);
    EXPECT_EQ(layout::childIndexOf(r, 0x80000000u, 0), 1u);
    const layout::Rect t{0, 0, 1, 0xFFFFFFFFu};
    EXPECT_EQ(layout::childRect(t, 0).h, 0x80000000u);
    EXPECT_EQ(layout::childIndexOf(t, 0, 0x80000000u), 1u);
}

// The CPU ray caster splits a region at x0 + ceil(w / 2) when it descends: at the root of
// the 2^32 - 1 wide vector that plane is x = 2^31 (the low child's columns hold 1, the high
// child's 2). A camera a little left of it, looking along +y at the y = 0 face, must see
// only 1; one a little right of it only 2. (Only the colours are checked: near 2^31 the
// float32 plane crossings of the spec are 256 columns apart and the eye lies on one, so
// the depths there are 0.) Before, the plane was x = 0 in 32 bits and positions were
// clamped to 10^9: each camera saw the other half.
TEST(Halves, RenderOfTheWideVector) {
    auto q = readFile(std::string(QS_VECTOR_DIR) + "/wide_4294967295x1x2_u8.qs");
    ASSERT_TRUE(q) << q.status().toString();
    auto renderer = QuadStackRenderer::create(*q, 1);
    ASSERT_TRUE(renderer) << renderer.status().toString();
    RenderSettings rs;
    rs.width = 32, rs.height = 16;
    rs.threads = 1;
    rs.tf.set(1, {{1, 0, 0}, 1.0f, true});
    rs.tf.set(2, {{0, 1, 0}, 1.0f, true});
    for (const double x : {2147483648.0 - 1024, 2147483648.0 + 1024}) {
        const bool low = x < 2147483648.0;
        rs.camera.eye = {x, -8, 1};
        rs.camera.target = {x, 1, 1};
        auto img = renderer->render(rs);
        ASSERT_TRUE(img) << img.status().toString();
        const test::HalfHits h = test::halfHits(*img, low);
        EXPECT_GT(h.hits, rs.width * rs.height / 4) << "eye x " << x;
        EXPECT_EQ(h.wrong, 0u) << "eye x " << x << ": " << h.wrong << " of " << h.hits << " hits show the other half";
    }
}

}  // namespace
}  // namespace qs
