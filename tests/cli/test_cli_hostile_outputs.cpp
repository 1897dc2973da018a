// Hostile file systems around the outputs of the `facerelight` command (issue 20): symbolic links
// planted at the names temporaries used to have, every spelling of an output that is an input,
// device nodes and FIFOs at the destination, the longest legal names, and fatal signals in the
// middle of a write. Outputs are written only where they were asked for, never over an input,
// and nothing is left behind (DESIGN §6).
#include "cli_harness.h"
#include "hostile_util.h"
#include "test_data.h"

#include <facerelight/image_io.h>
#include <facerelight/relight.h>

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <thread>

using namespace facerelight;
using namespace facerelight::test;
namespace fs = std::filesystem;

namespace {

// Runs in `dir` as the current folder, so that relative spellings mean what they say.
struct InFolder {
    explicit InFolder(const std::string& dir) : m_old(fs::current_path()) { fs::current_path(dir); }
    ~InFolder() { fs::current_path(m_old); }
    fs::path m_old;
};

long last_pid()
{
    std::ifstream in("/proc/sys/kernel/ns_last_pid");
    long pid = 0;
    in >> pid;
    return pid;
}

// True when the process has a file open below `dir` (a write in progress there).
bool writes_in(pid_t pid, const std::string& dir)
{
    std::error_code ec;
    for (const auto& e : fs::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec)) {
        std::error_code lec;
        const std::string target = fs::read_symlink(e.path(), lec).string();
        if (!lec && target.rfind(dir + "/", 0) == 0) return true;
    }
    return false;
}

bool supports_o_tmpfile(const std::string& dir)
{
    const int fd = ::open(dir.c_str(), O_TMPFILE | O_WRONLY, 0600);
    if (fd < 0) return false;
    ::close(fd);
    return true;
}

std::string write_style(const std::string& path)
{
    write_file(path,
               "{\"name\": \"mine\", \"description\": \"a test style\", \"source\": \"a test\", "
               "\"lights\": [{\"type\": \"directional\", \"azimuth\": 30, \"elevation\": 20}]}");
    return path;
}

}  // namespace

TEST(CliHostileOutputs, SymlinksPlantedAtTemporaryNamesRedirectNothing)
{
    // Before issue 20 temporaries were named ".<stem>.tmp<PID>-<N><ext>" (images) and
    // ".<name>.tmp<PID>" (text) and opened through whatever was there: links planted at the names
    // of the next few hundred PIDs made the run overwrite files outside the folder and left
    // out.exr a link. Now the temporary is unnamed (O_TMPFILE) or random and created O_EXCL.
    const std::string dir = scratch_dir();
    const std::string out = dir + "/out", victims = dir + "/victims";
    fs::create_directories(out);
    fs::create_directories(victims);
    write_file(victims + "/victim.exr", "precious image");
    write_file(victims + "/victim.json", "precious text");
    const std::string aov = make_aov(dir, "face.exr");
    const long next = last_pid() + 1;
    std::vector<std::string> planted;
    for (long p = next; p < next + 300; ++p) {
        const std::string pid = std::to_string(p);
        for (const std::string& name :
             {".out.tmp" + pid + "-0.exr", ".out.tmp" + pid + "-1.exr", ".style.json.tmp" + pid}) {
            const bool json = name.find(".json") != std::string::npos;
            fs::create_symlink(victims + (json ? "/victim.json" : "/victim.exr"), out + "/" + name);
            planted.push_back(name);
        }
    }
    // The destination itself a link to a file elsewhere: it is replaced, never written through.
    fs::create_symlink(victims + "/victim.exr", out + "/linked.exr");
    const auto r = run_host({aov, "--relight", "loop", "-o", out + "/out.exr", "--savestyle",
                             out + "/style.json", "-o", out + "/linked.exr"});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(file_bytes(victims + "/victim.exr"), "precious image");
    EXPECT_EQ(file_bytes(victims + "/victim.json"), "precious text");
    for (const char* name : {"/out.exr", "/style.json", "/linked.exr"}) {
        EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(out + name))) << name << " is a link";
    }
    EXPECT_NO_THROW(read_image(out + "/out.exr"));
    EXPECT_NO_THROW(read_image(out + "/linked.exr"));
    for (const std::string& name : planted) {
        ASSERT_TRUE(fs::is_symlink(fs::symlink_status(out + "/" + name))) << name;
    }
    EXPECT_EQ(list_dir(out).size(), planted.size() + 3) << "a temporary was left behind";
}

TEST(CliHostileOutputs, NoSpellingOfAnInputIsWrittenOver)
{
    // ./in.exr, an absolute path, a doubled slash, a detour through a folder, a symbolic link
    // and a hard link are all in.exr: refused before any work (no "read" line even with -v),
    // for -o, --savestyle and :identity-out= alike.
    const std::string dir = scratch_dir();
    InFolder here(dir);
    const std::string aov = make_aov(dir, "in.exr");
    const std::string png = make_png(dir, "photo.png");
    const std::string style = write_style(dir + "/style.json");
    write_file(dir + "/scene.json",
               "{\"lights\": [{\"type\": \"directional\", \"azimuth\": 30, \"elevation\": 20}]}");
    fs::create_directories(dir + "/sub");
    fs::create_symlink(dir + "/in.exr", dir + "/soft.exr");
    fs::create_hard_link(dir + "/in.exr", dir + "/hard.exr");
    fs::create_symlink(dir + "/style.json", dir + "/soft.json");
    fs::create_hard_link(dir + "/style.json", dir + "/hard.json");
    fs::create_hard_link(dir + "/photo.png", dir + "/hard.png");
    const std::vector<std::string> inputs = {aov, png, style, dir + "/scene.json"};
    for (const std::string& s :
         {std::string("./in.exr"), dir + "/in.exr", dir + "//in.exr", std::string("sub/../in.exr"),
          std::string("soft.exr"), std::string("hard.exr")}) {
        SCOPED_TRACE(s);
        expect_clean_failure({"in.exr", "--relight", "loop", "-o", s}, dir, inputs,
                             "it is one of this command's inputs");
        expect_clean_failure({"in.exr", "-o", "copy.exr", "--relight-from", "in.exr", "-o", s}, dir,
                             inputs, "it is one of this command's inputs");
    }
    for (const std::string& s :
         {std::string("style.json"), std::string("./style.json"), dir + "/style.json",
          std::string("soft.json"), std::string("hard.json")}) {
        SCOPED_TRACE(s);
        expect_clean_failure({"in.exr", "--relight", "style.json", "--savestyle", s}, dir, inputs,
                             "it is one of this command's inputs");
    }
    expect_clean_failure({"in.exr", "--scene", "scene.json", "--savestyle", "./scene.json"}, dir,
                         inputs, "it is one of this command's inputs");
    for (const std::string& s :
         {std::string("photo.png"), std::string("./photo.png"), std::string("hard.png")}) {
        SCOPED_TRACE(s);
        expect_clean_failure({"photo.png", "--decompose:identity-out=" + s, "-o", "face.exr"}, dir,
                             inputs, "it is one of this command's inputs");
    }
    // Before any work: with -v, nothing was read.
    const auto r = run_host({"-v", "in.exr", "--relight", "loop", "-o", "hard.exr"});
    EXPECT_NE(r.status, 0);
    EXPECT_EQ(r.err.find("facerelight: read "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("refusing to write hard.exr"), std::string::npos) << r.err;
}

TEST(CliHostileOutputs, FilesACommandFindsByItselfAreNotWrittenOver)
{
    // A style found by name in $FACERELIGHT_STYLE_PATH and the map a scene names are inputs too:
    // refused when the write comes (after the work), with the file intact.
    const std::string dir = scratch_dir();
    const std::string lib = dir + "/styles";
    fs::create_directories(lib);
    const std::string style = write_style(lib + "/mine.json");
    const std::string aov = make_aov(dir, "face.exr");
    expect_clean_failure({aov, "--relight", "mine", "--savestyle", style}, dir, {aov, style},
                         "it is one of this command's inputs", {{"FACERELIGHT_STYLE_PATH", lib}});
    const auto map = run_program({"oiiotool", "--pattern", "constant:color=0.5,0.5,0.5", "32x16",
                                  "3", "-d", "float", "-o", dir + "/map.exr"});
    ASSERT_EQ(map.status, 0) << map.err;
    write_file(dir + "/env.json", "{\"lights\": [{\"type\": \"env\", \"file\": \"map.exr\"}]}");
    expect_clean_failure({aov, "--scene", dir + "/env.json", "-o", dir + "/map.exr"}, dir,
                         {aov, dir + "/map.exr", dir + "/env.json"},
                         "it is one of this command's inputs");
}

TEST(CliHostileOutputs, DevicesAndFifosAtTheDestinationAreNeverReplaced)
{
    const std::string dir = scratch_dir();
    const std::string aov = make_aov(dir, "face.exr");
    ASSERT_EQ(::mkfifo((dir + "/fifo.exr").c_str(), 0600), 0);
    expect_clean_failure({aov, "-o", dir + "/fifo.exr"}, dir, {aov}, "not a regular file", {}, 120);
    EXPECT_TRUE(fs::is_fifo(dir + "/fifo.exr"));
    ASSERT_EQ(::mkfifo((dir + "/fifo.json").c_str(), 0600), 0);
    expect_clean_failure({aov, "--savestyle", dir + "/fifo.json"}, dir, {aov}, "not a regular file",
                         {}, 120);
    EXPECT_TRUE(fs::is_fifo(dir + "/fifo.json"));
    // A character device named *.exr (the node of /dev/null; making one needs root).
    if (::mknod((dir + "/null.exr").c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0) {
        expect_clean_failure({aov, "-o", dir + "/null.exr"}, dir, {aov}, "not a regular file");
        EXPECT_TRUE(fs::is_character_file(dir + "/null.exr"));
    }
}

TEST(CliHostileOutputs, TheLongestLegalNamesAreWritten)
{
    // 254 and 255 bytes are legal names (NAME_MAX); a temporary named after them must still fit.
    const std::string dir = scratch_dir();
    const std::string aov = make_aov(dir, "face.exr");
    const std::string a = std::string(250, 'a') + ".exr", b = std::string(251, 'b') + ".exr";
    const std::string c = std::string(250, 'c') + ".json";
    ASSERT_EQ(b.size(), 255u);
    const auto r = run_host({aov, "-o", dir + "/" + a, "--relight", "loop", "-o", dir + "/" + b,
                             "--savestyle", dir + "/" + c});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NO_THROW(read_image(dir + "/" + a));
    EXPECT_NO_THROW(read_image(dir + "/" + b));
    EXPECT_TRUE(fs::is_regular_file(dir + "/" + c));
    EXPECT_EQ(list_dir(dir), (std::vector<std::string>{a, b, c, "face.exr"}));
    expect_clean_failure({aov, "-o", dir + "/" + std::string(252, 'd') + ".exr"}, dir, {aov});
}

// kill -9 (or a crash) in the fall-back without O_TMPFILE leaves a named temporary; the next
// successful write of the same output there (forced with FACERELIGHT_NO_TMPFILE=1) removes such
// leftovers of its own — and nothing else: not a fresh one (a write in progress), not another
// output's, not a link (nor what it points to), not a name of another shape. Where O_TMPFILE
// works nothing is left to sweep and the folder is not read.
TEST(CliHostileOutputs, AWriteRemovesTheStaleTemporariesOfItsOwnOutput)
{
    const std::string dir = scratch_dir();
    const std::string aov = make_aov(dir, "face.exr");
    const std::string target = dir + "/target.exr";
    write_file(target, "not mine");
    auto plant = [&](const std::string& name, bool old, bool link = false) {
        const std::string p = dir + "/" + name;
        if (link)
            fs::create_symlink(target, p);
        else
            write_file(p, "half a file");
        if (old) {
            const timespec times[2] = {{std::time(nullptr) - 7200, 0},
                                       {std::time(nullptr) - 7200, 0}};
            ASSERT_EQ(::utimensat(AT_FDCWD, p.c_str(), times, AT_SYMLINK_NOFOLLOW), 0) << p;
        }
    };
    plant(".out.tmp-abcdefgh2345.exr", true);        // stale: removed
    plant(".out.tmp-zzzzzzzzzzzz.exr", true);        // stale: removed
    plant(".out.tmp-bbbbbbbbbbbb.exr", false);       // fresh: a write in progress
    plant(".other.tmp-cccccccccccc.exr", true);      // another output's
    plant(".out.tmp-dddddddddddd.exr", true, true);  // a link
    plant(".out.tmp-ABCDEFGH2345.exr", true);        // not a token this writer makes
    plant(".out.tmp-abcdefgh2345.exr.keep", true);   // another shape
    const std::map<std::string, std::string> named = {{"FACERELIGHT_NO_TMPFILE", "1"}};
    if (supports_o_tmpfile(dir)) {
        const auto unnamed = run_host({aov, "-o", dir + "/out.exr"});
        ASSERT_EQ(unnamed.status, 0) << unnamed.err;
        EXPECT_EQ(unnamed.err.find("stale"), std::string::npos) << unnamed.err;
        EXPECT_EQ(list_dir(dir).size(), 10u);  // the 7 planted, target, face, out
    }
    const auto r = run_host({aov, "-o", dir + "/out.exr"}, named);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("removed 2 stale temporaries of it"), std::string::npos) << r.err;
    EXPECT_EQ(list_dir(dir),
              (std::vector<std::string>{".other.tmp-cccccccccccc.exr", ".out.tmp-ABCDEFGH2345.exr",
                                        ".out.tmp-abcdefgh2345.exr.keep",
                                        ".out.tmp-bbbbbbbbbbbb.exr", ".out.tmp-dddddddddddd.exr",
                                        "face.exr", "out.exr", "target.exr"}));
    EXPECT_EQ(file_bytes(target), "not mine");
    // The next write finds nothing stale and says nothing.
    const auto again = run_host({aov, "-o", dir + "/out.exr"}, named);
    ASSERT_EQ(again.status, 0) << again.err;
    EXPECT_EQ(again.err.find("stale"), std::string::npos) << again.err;
}

TEST(CliHostileOutputs, SignalsDuringAWriteLeaveNoTemporaryFile)
{
    // SIGINT, SIGTERM and SIGHUP in the middle of writing an EXR end the process by that signal
    // and leave no temporary: an unnamed one vanishes with the process, a named one (forced with
    // FACERELIGHT_NO_TMPFILE=1, the fall-back where O_TMPFILE is missing) is removed by the
    // host's handler. kill -9 leaves nothing either where O_TMPFILE works.
    const std::string dir = scratch_dir();
    const std::string in = dir + "/in", out = dir + "/out";
    fs::create_directories(in);
    const auto big = run_program({"oiiotool", "--pattern", "noise:type=uniform", "2048x2048", "4",
                                  "-d", "float", "-o", in + "/big.exr"});
    ASSERT_EQ(big.status, 0) << big.err;
    struct Case {
        int sig;
        bool named;
    };
    std::vector<Case> cases;
    for (int sig : {SIGINT, SIGTERM, SIGHUP})
        for (bool named : {false, true}) cases.push_back({sig, named});
    if (supports_o_tmpfile(dir)) cases.push_back({SIGKILL, false});
    for (const Case& k : cases) {
        SCOPED_TRACE(std::string(strsignal(k.sig)) + (k.named ? ", named temporaries" : ""));
        fs::remove_all(out);
        fs::create_directories(out);
        std::map<std::string, std::string> env;
        if (k.named) env["FACERELIGHT_NO_TMPFILE"] = "1";
        Child child = start_host({in + "/big.exr", "-o:compression=zip", out + "/a.exr", "-o",
                                  out + "/b.exr", "-o", out + "/c.exr"},
                                 env);
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
        bool sent = false;
        while (!child.finished() && std::chrono::steady_clock::now() < deadline) {
            if (writes_in(child.pid(), out)) {
                ::kill(child.pid(), k.sig);
                sent = true;
                break;
            }
            std::this_thread::sleep_for(std::chrono::microseconds(500));
        }
        const RunResult r = child.wait(300);
        ASSERT_TRUE(sent) << "the run ended before a write was seen: " << r.err;
        EXPECT_EQ(r.status, 128 + k.sig) << r.err;
        // Only complete outputs may be there (the ones finished before the signal).
        for (const std::string& name : list_dir(out)) {
            EXPECT_NE(name[0], '.') << "temporary left behind: " << name;
            if (name[0] != '.') {
                EXPECT_NO_THROW(read_image(out + "/" + name)) << name;
            }
        }
    }
}
