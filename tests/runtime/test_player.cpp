// aam-play end to end on the committed Cootes fixture: every output kind, expressions by name,
// and bad input (a bad line, a truncated model, a missing file) failing clearly without leaving
// a half-written file; the shipped config; outputs that are symlinks, FIFOs, device nodes or on
// a full disk (a tmpfs of the test's own, root only); live stdin and frame times. Runs the
// built program, so it is not part of the cross-built tests.
#include "../output/fifo_reader.h"
#include "synthetic_model.h"

#include <catch2/catch.hpp>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

struct Run {
    int exit_code;
    std::string err;
};

struct TempDir {
    TempDir() : path(fs::temp_directory_path() / ("aam-play-test-" + std::to_string(::getpid())))
    {
        fs::create_directories(path);
    }
    ~TempDir() { fs::remove_all(path); }
    fs::path path;
};

// `shell_prefix` runs before the program in the same shell (e.g. "ulimit -f 4096; ").
Run play(const std::string& args, const fs::path& dir, const std::string& shell_prefix = "")
{
    const std::string err = (dir / "stderr.txt").string();
    const std::string command = shell_prefix + std::string(AAM_BINARY_DIR) + "/tools/aam-play " + args + " 2> " + err;
    const int status = std::system(command.c_str());
    std::ifstream in(err);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, std::string(std::istreambuf_iterator<char>(in), {})};
}

void writeText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

const std::string kModel = std::string(AAM_RUNTIME_FIXTURES) + "/cootes-colour.aamq";


}  // namespace

TEST_CASE("aam-play writes Y4M, raw frames and image folders", "[runtime][player]")
{
    TempDir t;
    const fs::path params = t.path / "c.txt";
    writeText(params, "0\n# a comment\n\n30, -20 10\nheld-out-0782\n");
    const std::string base = "--model " + kModel + " --params-file " + params.string() + " --size 64x48 --fps 25 ";

    Run r = play(base + "-o " + (t.path / "a.y4m").string(), t.path);
    REQUIRE(r.exit_code == 0);
    const std::string header = "YUV4MPEG2 W64 H48 F25:1 Ip A1:1 C444\n";
    CHECK(fs::file_size(t.path / "a.y4m") == header.size() + 3 * (6 + 64 * 48 * 3));
    {
        std::ifstream in(t.path / "a.y4m", std::ios::binary);
        std::string first(header.size(), 0);
        in.read(first.data(), long(first.size()));
        CHECK(first == header);
    }
    r = play(base + "--format gray8 -o " + (t.path / "g.y4m").string(), t.path);
    REQUIRE(r.exit_code == 0);
    CHECK(fs::file_size(t.path / "g.y4m") == std::string("YUV4MPEG2 W64 H48 F25:1 Ip A1:1 Cmono\n").size() + 3 * (6 + 64 * 48));

    r = play(base + "--raw --format rgb565be -o " + (t.path / "f.raw").string(), t.path);
    REQUIRE(r.exit_code == 0);
    CHECK(fs::file_size(t.path / "f.raw") == 3u * 64 * 48 * 2);
    r = play(base + "--raw --format xrgb8888 -o " + (t.path / "x.raw").string(), t.path);
    REQUIRE(r.exit_code == 0);
    CHECK(fs::file_size(t.path / "x.raw") == 3u * 64 * 48 * 4);

    for (const char* type : {"png", "ppm", "pgm"}) {
        const fs::path folder = t.path / type;
        r = play(base + "--image " + type + " -o " + folder.string() + "/", t.path);
        INFO(type << ": " << r.err);
        REQUIRE(r.exit_code == 0);
        for (const char* name : {"000001", "000002", "000003"})
            CHECK(fs::exists(folder / (std::string(name) + "." + type)));
        CHECK_FALSE(fs::exists(folder / (std::string("000004.") + type)));
    }
    const auto ppm = aamtest::readFile((t.path / "ppm" / "000001.ppm").c_str());
    CHECK(ppm.size() == std::string("P6\n64 48\n255\n").size() + 64 * 48 * 3);
    // The expression line renders the same as its c written out is not checked here: that it
    // renders at all (frame 3) shows the name was found.
}

TEST_CASE("aam-play refuses bad input clearly and leaves no half-written output", "[runtime][player]")
{
    TempDir t;
    const fs::path good = t.path / "good.txt", bad = t.path / "bad.txt";
    writeText(good, "0\n");
    writeText(bad, "1 2 3\n4 five 6\n");
    const fs::path out = t.path / "out.y4m";
    writeText(out, "previous contents");

    Run r = play("--model " + kModel + " --params-file " + bad.string() + " -o " + out.string(), t.path);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("bad.txt:2") != std::string::npos);
    CHECK(aamtest::readFile(out.c_str()).size() == std::string("previous contents").size());  // untouched
    for (const auto& entry : fs::directory_iterator(t.path))
        CHECK(entry.path().filename().string().find(".tmp") == std::string::npos);

    writeText(bad, "1 2 3 4 5 6 7 8 9 10 11 12\n");  // the model has 11 modes
    r = play("--model " + kModel + " --params-file " + bad.string() + " -o " + out.string(), t.path);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("more than the model's 11") != std::string::npos);

    writeText(bad, "frown\n");
    r = play("--model " + kModel + " --params-file " + bad.string() + " -o " + out.string(), t.path);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("frown") != std::string::npos);

    // A truncated model: the loader's message names the file and the problem.
    const auto model = aamtest::readFile(kModel.c_str());
    {
        std::ofstream(t.path / "cut.aamq", std::ios::binary).write(reinterpret_cast<const char*>(model.data()), 5000);
    }
    r = play("--model " + (t.path / "cut.aamq").string() + " --params-file " + good.string() + " -o " + out.string(),
             t.path);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("cut.aamq") != std::string::npos);
    CHECK(r.err.find("truncated") != std::string::npos);

    r = play("--model " + (t.path / "missing.aamq").string() + " --params-file " + good.string() + " -o " + out.string(),
             t.path);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("missing.aamq") != std::string::npos);

    r = play("--model " + kModel + " --params-file " + good.string() + " -o " + out.string() + " --size 0x5", t.path);
    CHECK(r.exit_code == 2);
    r = play("--model " + kModel + " --params-file " + good.string() + " -o " + out.string() + " --format rgb", t.path);
    CHECK(r.exit_code == 2);
    // A full disk: /dev/full refuses every write.
    if (fs::exists("/dev/full")) {
        r = play("--model " + kModel + " --params-file " + good.string() + " -o - > /dev/full", t.path);
        CHECK(r.exit_code == 1);
        CHECK(r.err.find("write error") != std::string::npos);
    }
}

namespace {

const fs::path kSourceRoot = fs::path(AAM_RUNTIME_FIXTURES).parent_path().parent_path().parent_path();

// The shipped firmware-config/aam-play.conf as it is, only its two board paths (the model and
// the idle script) pointed at files of this tree.
fs::path shippedConfigFor(const fs::path& dir, const std::string& model)
{
    const auto bytes = aamtest::readFile((kSourceRoot / "firmware-config" / "aam-play.conf").c_str());
    std::string text(bytes.begin(), bytes.end());
    auto replace = [&](const std::string& from, const std::string& to) {
        const std::size_t at = text.find(from);
        REQUIRE(at != std::string::npos);
        text.replace(at, from.size(), to);
    };
    replace("/var/lib/aam-play/face.aamq", model);
    replace("/etc/aam-avatar/idle.script", (kSourceRoot / "firmware-config" / "examples" / "idle.script").string());
    const fs::path conf = dir / "aam-play.conf";
    writeText(conf, text);
    return conf;
}

}  // namespace

TEST_CASE("aam-play starts from the shipped config (its model handed on as --model=PATH)", "[runtime][player]")
{
    TempDir t;
    const fs::path conf = shippedConfigFor(t.path, kModel);
    const fs::path fb = t.path / "fb.raw";
    // The board's display, OSC port and stream port (9100 on every address) replaced on the
    // command line, as a test on this machine must: free ports, on loopback.
    const std::string display = " --display fbdev:" + fb.string() +
                                " --fb-mode 240x240-16 --osc-port 0 --input osc,stream:0 --stream-bind 127.0.0.1 ";
    Run r = play("--config " + conf.string() + display + "--frames 2", t.path);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(fs::file_size(fb) == 240u * 240 * 2);
    CHECK(r.err.find("2 frames 240x240") != std::string::npos);

    // The README's panel check comes before the model is installed: the test pattern does not
    // need the model the config names.
    const fs::path no_model = shippedConfigFor(t.path, (t.path / "not-installed.aamq").string());
    r = play("--config " + no_model.string() + display + "--test-pattern --frames 2", t.path);
    INFO(r.err);
    CHECK(r.exit_code == 0);
    // The config takes the call; the bars do without it (its decoder would need the model).
    CHECK(r.err.find("--test-pattern: the avatar stream input (port 0) is not opened") != std::string::npos);
}

TEST_CASE("aam-play takes --key=value for its own options", "[runtime][player]")
{
    TempDir t;
    const fs::path params = t.path / "c.txt";
    writeText(params, "0\n");
    const fs::path out = t.path / "a.raw";
    Run r = play("--model=" + kModel + " --params-file=" + params.string() + " --size=32x16 --format=gray8 --raw=true"
                 " --output=" + out.string(), t.path);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(fs::file_size(out) == 32u * 16);
    r = play("--model=" + kModel + " --params-file=" + params.string() + " --raw=maybe -o " + out.string(), t.path);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("--raw=maybe") != std::string::npos);
}

TEST_CASE("aam-play -o follows a symlink and writes through a FIFO or device, replacing neither", "[runtime][player]")
{
    TempDir t;
    const fs::path params = t.path / "c.txt";
    writeText(params, "0\n30 -20 10\n");
    const std::string base = "--model " + kModel + " --params-file " + params.string() + " --size 16x8 -q ";
    const std::size_t y4m_bytes = std::string("YUV4MPEG2 W16 H8 F30:1 Ip A1:1 C444\n").size() + 2 * (6 + 16 * 8 * 3);

    const fs::path real = t.path / "real.y4m", link = t.path / "link.y4m";
    writeText(real, "old");
    fs::create_symlink("real.y4m", link);
    Run r = play(base + "-o " + link.string(), t.path);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(fs::is_symlink(link));
    CHECK(fs::file_size(real) == y4m_bytes);

    const fs::path fifo = t.path / "pipe";
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    aam::test::FifoReader reader(fifo.string());
    r = play(base + "-o " + fifo.string(), t.path);
    CHECK(r.exit_code == 0);
    CHECK(reader.finish().size() == y4m_bytes);
    CHECK(fs::is_fifo(fifo));

    // A private null device node (root only): written through, still a device afterwards.
    const fs::path null = t.path / "null";
    if (::mknod(null.c_str(), S_IFCHR | 0600, makedev(1, 3)) == 0) {
        r = play(base + "-o " + null.string(), t.path);
        CHECK(r.exit_code == 0);
        CHECK(fs::is_character_file(null));
    }
    for (const auto& entry : fs::directory_iterator(t.path))
        CHECK(entry.path().filename().string().find(".tmp") == std::string::npos);
}

TEST_CASE("aam-play -o x.png writes one PNG, and refuses more than one frame", "[runtime][player]")
{
    TempDir t;
    const fs::path one = t.path / "one.txt", two = t.path / "two.txt", png = t.path / "x.png";
    writeText(one, "0\n");
    writeText(two, "0\n30 -20 10\n");
    const std::string base = "--model " + kModel + " --size 16x8 -o " + png.string() + " --params-file ";
    Run r = play(base + one.string(), t.path);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const auto bytes = aamtest::readFile(png.c_str());
    REQUIRE(bytes.size() > 8);
    CHECK(std::string(bytes.begin() + 1, bytes.begin() + 4) == "PNG");

    r = play(base + two.string(), t.path);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("x.png: names one image, but there is more than one frame") != std::string::npos);
    CHECK(aamtest::readFile(png.c_str()) == bytes);  // the earlier image is kept
    r = play(base + one.string() + " --raw", t.path);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("--raw writes a stream, not an image") != std::string::npos);
}

namespace {

// A 1 MiB tmpfs of the test's own (root only), filled up on request: a real full disk.
struct SmallDisk {
    explicit SmallDisk(const fs::path& where) : path(where)
    {
        fs::create_directories(path);
        mounted = ::mount("tmpfs", path.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, "size=1m") == 0;
    }
    ~SmallDisk()
    {
        if (mounted)
            ::umount2(path.c_str(), MNT_DETACH);
    }
    void fill() const
    {
        std::FILE* f = std::fopen((path / "filler").c_str(), "wb");
        REQUIRE(f);
        static const char block[4096] = {};
        std::setvbuf(f, nullptr, _IONBF, 0);
        while (std::fwrite(block, 1, sizeof block, f) == sizeof block) {
        }
        std::fclose(f);
    }
    fs::path path;
    bool mounted = false;
};

}  // namespace

TEST_CASE("aam-play on a full disk: PNG folder output fails, naming the file, and keeps the good frames",
          "[runtime][player]")
{
    TempDir t;
    SmallDisk disk(t.path / "disk");
    if (!disk.mounted) {
        WARN("cannot mount a tmpfs here (not root?): " << std::strerror(errno));
        return;
    }
    const fs::path one = t.path / "one.txt", many = t.path / "many.txt", out = disk.path / "out";
    writeText(one, "0\n");
    std::string lines;
    for (int i = 0; i < 20; ++i)
        lines += std::to_string(i) + " -10 5\n";
    writeText(many, lines);
    const std::string base = "--model " + kModel + " --size 64x48 -o " + out.string() + "/ --params-file ";
    Run r = play(base + one.string(), t.path);
    REQUIRE(r.exit_code == 0);
    const auto good = aamtest::readFile((out / "000001.png").c_str());
    REQUIRE(good.size() > 100);

    disk.fill();
    r = play(base + many.string(), t.path);
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("000001.png") != std::string::npos);
    CHECK(r.err.find("No space left on device") != std::string::npos);
    CHECK(r.err.find("20 frames") == std::string::npos);
    CHECK(aamtest::readFile((out / "000001.png").c_str()) == good);
    for (const auto& entry : fs::directory_iterator(out))
        CHECK(entry.path().filename() == "000001.png");  // no truncated images, no temporaries

    // The same for one image and for PPM frames.
    r = play("--model " + kModel + " --size 64x48 -o " + (out / "000001.png").string() + " --params-file " + one.string(),
             t.path);
    CHECK(r.exit_code == 1);
    CHECK(aamtest::readFile((out / "000001.png").c_str()) == good);
    r = play(base + many.string() + " --image ppm", t.path);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("000001.ppm") != std::string::npos);
}

TEST_CASE("aam-play -v frame times include the file output", "[runtime][player]")
{
    TempDir t;
    // A Y4M frame of 240x240 (172 kB) does not fit the pipe's 64 kB buffer: its write ends only
    // once 107 kB of it have been read, which takes at least two reads of at most 64 kB, and the
    // reader pauses 100 ms after each, so writing a frame takes >= 100 ms.
    const fs::path fifo = t.path / "slow";
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    aam::test::FifoReader reader(fifo.string(), std::chrono::milliseconds(100));
    const std::string script = (kSourceRoot / "firmware-config" / "examples" / "idle.script").string();
    Run r = play("--model " + kModel + " --script " + script + " --fps 2 --frames 4 --pace true -v -o " + fifo.string(),
                 t.path);
    reader.finish();
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    int reports = 0;
    for (std::size_t at = r.err.find("frame time p50 "); at != std::string::npos; at = r.err.find("frame time p50 ", at + 1)) {
        const double p50 = std::atof(r.err.c_str() + at + 15);
        CHECK(p50 >= 50.0);  // ms: the writes, not only the render (well under 1 ms)
        ++reports;
    }
    CHECK(reports >= 1);
    CHECK(r.err.find(" 0.0 fps") == std::string::npos);  // no report of an empty last second
}

TEST_CASE("aam-play --script into a file plays the script once to its last keyframe, --loop repeats it",
          "[runtime][player]")
{
    TempDir t;
    const std::string script = (kSourceRoot / "firmware-config" / "examples" / "idle.script").string();
    const fs::path out = t.path / "idle.y4m";
    const std::size_t header = std::string("YUV4MPEG2 W32 H24 F30:1 Ip A1:1 C444\n").size(), frame = 6 + 32 * 24 * 3;
    // The file size is limited (4 MiB, 180 times what the right answer writes) so that a player
    // that never ends fails here instead of filling the disk.
    const std::string limit = "ulimit -f 4096; ";
    Run r = play("--model " + kModel + " --script " + script + " --size 32x24 -o " + out.string(), t.path, limit);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    // The idle script's last keyframe is at 6 s: frames 0..180 at 30 fps.
    CHECK(fs::file_size(out) == header + 181 * frame);
    CHECK(r.err.find("181 frames") != std::string::npos);

    r = play("--model " + kModel + " --script " + script + " --loop --frames 200 --size 32x24 -o " + out.string(),
             t.path, limit);
    REQUIRE(r.exit_code == 0);
    CHECK(fs::file_size(out) == header + 200 * frame);
    // The loop's period is 6 s: frame 181 (6.03 s) shows what frame 1 (0.03 s) showed.
    const std::vector<std::uint8_t> y4m = aamtest::readFile(out.c_str());
    auto frameBytes = [&](std::size_t i) {
        const auto begin = y4m.begin() + long(header + i * frame + 6);
        return std::vector<std::uint8_t>(begin, begin + long(frame - 6));
    };
    CHECK(frameBytes(181) == frameBytes(1));
    CHECK(frameBytes(45) != frameBytes(1));
}

TEST_CASE("aam-play: the example idle script is in sd, so it moves the model by 1.5 sd of its first mode",
          "[runtime][player]")
{
    TempDir t;
    const aamtest::AlignedBytes bytes(aamtest::readFile(kModel.c_str()));
    aamrt::Model model;
    REQUIRE(model.load(bytes.data.get(), bytes.size) == aamrt::Status::Ok);
    const std::string script = (kSourceRoot / "firmware-config" / "examples" / "idle.script").string();
    // Frame 45 at 30 fps is the keyframe at 1.5 s: "1.5 0 0" in sd.
    Run r = play("--model " + kModel + " --script " + script + " --frames 46 --size 64x48 --image ppm -o " +
                     (t.path / "idle").string() + "/",
                 t.path);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    char c0[32];
    std::snprintf(c0, sizeof c0, "%.9g 0 0\n", double(1.5f * model.modeSd(0)));
    writeText(t.path / "c.txt", c0);
    r = play("--model " + kModel + " --params-file " + (t.path / "c.txt").string() + " --size 64x48 -o " +
                 (t.path / "expected.ppm").string(),
             t.path);
    REQUIRE(r.exit_code == 0);
    const auto expected = aamtest::readFile((t.path / "expected.ppm").c_str());
    CHECK(aamtest::readFile((t.path / "idle" / "000046.ppm").c_str()) == expected);
    CHECK(aamtest::readFile((t.path / "idle" / "000001.ppm").c_str()) != expected);  // the mean face
}

TEST_CASE("aam-play --input stdin: at the end of input the face still moves to the last target", "[runtime][player]")
{
    TempDir t;
    const fs::path lines = t.path / "lines.txt", out = t.path / "frames", target = t.path / "target.ppm";
    writeText(lines, "60 -30 20\nheld-out-0782\n");  // both arrive in the first read, then EOF
    Run r = play("--model " + kModel + " --input stdin --pace false --size 32x24 --image ppm -o " + out.string() +
                     "/ < " + lines.string(),
                 t.path);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    std::size_t frames = 0;
    for (const auto& entry : fs::directory_iterator(out))
        frames += entry.path().extension() == ".ppm";
    // Smoothing 0.1 s at 30 fps covers 28% of the way a frame: about 25 frames to 0.1%.
    CHECK(frames > 10);
    CHECK(frames < 60);

    // The last frame is the expression itself, as batch mode renders it.
    writeText(t.path / "expr.txt", "held-out-0782\n");
    r = play("--model " + kModel + " --params-file " + (t.path / "expr.txt").string() + " --size 32x24 -o " +
                 target.string(),
             t.path);
    REQUIRE(r.exit_code == 0);
    char last[32];
    std::snprintf(last, sizeof last, "%06zu.ppm", frames);
    CHECK(aamtest::readFile((out / last).c_str()) == aamtest::readFile(target.c_str()));
}

TEST_CASE("aam-play's messages say what is wrong", "[runtime][player]")
{
    TempDir t;
    const fs::path params = t.path / "c.txt", out = t.path / "out.y4m";
    const std::string base = "--model " + kModel + " --size 16x8 -o " + out.string() + " --params-file " + params.string();

    // An empty value would shift the later values to earlier parameters.
    writeText(params, "1,,2\n");
    Run r = play(base, t.path);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("c.txt:1: empty value") != std::string::npos);
    writeText(params, "0\n,1\n");
    r = play(base, t.path);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("c.txt:2: empty value") != std::string::npos);
    writeText(params, "1, 2,\n");  // a trailing comma shifts nothing
    CHECK(play(base, t.path).exit_code == 0);

    // Values beyond float range, infinite or NaN: said once, with the line.
    writeText(params, "0\n1e40\ninf 1\nnan\n");
    r = play(base, t.path);
    INFO(r.err);
    CHECK(r.exit_code == 0);
    CHECK(r.err.find("c.txt:2: warning: a NaN or infinite value") != std::string::npos);
    CHECK(r.err.find("c.txt:3") == std::string::npos);

    // A NUL byte is not a long line.
    writeText(params, std::string("0 1\0 2\n", 7));
    r = play(base, t.path);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("c.txt:1: a NUL byte in the line") != std::string::npos);

    writeText(params, "0\n");
    r = play("--model " + kModel + " --params-file " + params.string() + " -o " + out.string() + " --size 4294967297x1",
             t.path);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("--size must be WxH with sides 1..8192, got: 4294967297x1") != std::string::npos);

    r = play("--model " + t.path.string() + " --params-file " + params.string() + " -o " + out.string(), t.path);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(t.path.string() + ": is a folder, not a model file") != std::string::npos);
}

TEST_CASE("aam-play checks a model's header before reading the whole file", "[runtime][player]")
{
    TempDir t;
    const fs::path params = t.path / "c.txt", out = t.path / "out.y4m", big = t.path / "big.aamq";
    writeText(params, "0\n");
    // 3 GB of nothing (sparse): refused from its first bytes, at once.
    std::ofstream(big).put('x');
    fs::resize_file(big, 3ull << 30);
    const auto start = std::chrono::steady_clock::now();
    Run r = play("--model " + big.string() + " --params-file " + params.string() + " -o " + out.string(), t.path);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("big.aamq: not an .aamq model") != std::string::npos);
    CHECK(seconds < 3.0);  // reading 3 GB first took longer, and its message differs anyway

    // A real model with bytes appended: its header says how long it is.
    auto model = aamtest::readFile(kModel.c_str());
    model.resize(model.size() + 100);
    std::ofstream(t.path / "long.aamq", std::ios::binary).write(reinterpret_cast<const char*>(model.data()), long(model.size()));
    r = play("--model " + (t.path / "long.aamq").string() + " --params-file " + params.string() + " -o " + out.string(),
             t.path);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("long.aamq: longer than its header says") != std::string::npos);
}

TEST_CASE("aam-play --display drm: on something that is not a DRM device says so", "[runtime][player]")
{
    TempDir t;
    const fs::path fake = t.path / "fb0";
    writeText(fake, std::string(4096, '\0'));
    Run r = play("--test-pattern --frames 1 --display drm:" + fake.string(), t.path);
    CHECK(r.exit_code == 1);
    if (r.err.find("built without libdrm") != std::string::npos)
        return;
    CHECK(r.err.find("fb0: is not a DRM device") != std::string::npos);
}

TEST_CASE("aam-play --on-stop keep with a DRM display says the frame cannot stay", "[runtime][player]")
{
    TempDir t;
    const fs::path fake = t.path / "card0";
    writeText(fake, "x");
    Run r = play("--test-pattern --frames 1 --on-stop keep --display drm:" + fake.string(), t.path);
    CHECK(r.exit_code == 1);  // a file is no DRM device; the note comes first
    CHECK(r.err.find("on-stop keep cannot keep the last frame on a DRM display") != std::string::npos);
}
