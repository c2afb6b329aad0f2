// Options: the config file, the command line winning over it, and the pass-through of the
// program's own options.
#include "player_options.h"
#include "test_helpers.h"

#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

using namespace aam::player;
using aam::player::test::TempDir;

namespace {

int parse(std::vector<std::string> args, PlayerOptions& o, std::vector<std::string>& rest, Diagnostic& diag)
{
    std::vector<const char*> argv = {"aam-play"};
    for (const std::string& a : args)
        argv.push_back(a.c_str());
    return parsePlayerOptions(int(argv.size()), argv.data(), o, rest, diag);
}

}  // namespace

TEST_CASE("config text: key = value lines, comments, quotes, errors name the line")
{
    std::vector<ConfigEntry> entries;
    Diagnostic diag;
    REQUIRE(parseConfigText("# player\nfps = 25\n\n  display=fbdev:/dev/fb1  # SPI panel\nscript = \"a b.script\"\n",
                            "play.conf", entries, diag) == 0);
    REQUIRE(entries.size() == 3);
    CHECK(entries[0].key == "fps");
    CHECK(entries[0].value == "25");
    CHECK(entries[0].line == 2);
    CHECK(entries[1].value == "fbdev:/dev/fb1");
    CHECK(entries[2].value == "a b.script");

    entries.clear();
    CHECK(parseConfigText("fps = 25\nrotate 90\n", "play.conf", entries, diag) == -EINVAL);
    CHECK(std::string(diag.text) == "play.conf:2: expected 'key = value', got 'rotate 90'");
    entries.clear();
    CHECK(parseConfigText("fps = 25\nfps = 30\n", "play.conf", entries, diag) == -EINVAL);
    CHECK(std::string(diag.text) == "play.conf:2: 'fps' is already set on line 1");
    entries.clear();
    CHECK(parseConfigText("Frame Rate = 25\n", "play.conf", entries, diag) == -EINVAL);
    CHECK(std::string(diag.text) == "play.conf:1: 'Frame Rate' is not an option name (a-z, 0-9, '-')");
    entries.clear();
    CHECK(parseConfigText("config = other.conf\n", "play.conf", entries, diag) == -EINVAL);
}

TEST_CASE("options: the config file gives defaults, the command line wins")
{
    TempDir dir;
    std::string conf = dir.file("aam-play.conf");
    aam::player::test::writeText(conf,
                                 "fps = 25\n"
                                 "display = fbdev:/dev/fb1\n"
                                 "rotate = 90\n"
                                 "byte-swap = true\n"
                                 "input = stdin,osc\n"
                                 "osc-port = 9100\n"
                                 "verbose = true\n"
                                 "model = /opt/aam/face.aamq\n"  // aam-play's own option
                                 "format = rgb565\n"
                                 "raw = true\n"
                                 "size = 240x240\n"
                                 "loop-forever = false\n");
    PlayerOptions o;
    std::vector<std::string> rest;
    Diagnostic diag;
    REQUIRE(parse({"--config", conf, "--fps=60", "--rotate", "180", "--size", "320x240", "-o", "-"}, o, rest, diag) ==
            0);
    CHECK(o.fps == 60.0);  // command line wins
    CHECK(o.rotate == 180);
    CHECK(o.display == DisplayKind::Fbdev);
    CHECK(o.displayPath == "/dev/fb1");
    CHECK(o.byteSwap);
    CHECK(o.stdinInput);
    CHECK(o.oscInput);
    CHECK(o.oscPort == 9100);
    CHECK(o.verbose == 1);
    CHECK(o.configFile == conf);
    // The program's own options: config values first (unless given on the command line), then
    // the command line in order. "false" flags are left out.
    CHECK(rest == std::vector<std::string>{"--model=/opt/aam/face.aamq", "--format=rgb565", "--raw", "--size",
                                           "320x240", "-o", "-"});
}

TEST_CASE("options: values are checked with the place they came from")
{
    TempDir dir;
    std::string conf = dir.file("bad.conf");
    aam::player::test::writeText(conf, "fps = 25\nrotate = 45\n");
    PlayerOptions o;
    std::vector<std::string> rest;
    Diagnostic diag;
    CHECK(parse({"--config", conf}, o, rest, diag) == -EINVAL);
    CHECK(std::string(diag.text) == conf + ":2: bad value '45' for rotate (expected 0, 90, 180 or 270)");
    CHECK(parse({"--fps", "fast"}, o, rest, diag) == -EINVAL);
    CHECK(std::string(diag.text) == "--fps: bad value 'fast' for fps (expected a rate in (0, 1000])");
    CHECK(parse({"--display", "hdmi"}, o, rest, diag) == -EINVAL);
    CHECK(parse({"--input", "midi"}, o, rest, diag) == -EINVAL);
    CHECK(parse({"--fb-mode", "240x240-24"}, o, rest, diag) == -EINVAL);
    CHECK(parse({"--margin", "0.7"}, o, rest, diag) == -EINVAL);
    CHECK(parse({"--background", "blue"}, o, rest, diag) == -EINVAL);
    CHECK(parse({"--fps"}, o, rest, diag) == -EINVAL);
    CHECK(std::string(diag.text) == "--fps needs a value");
    CHECK(parse({"--config", dir.file("missing.conf")}, o, rest, diag) == -ENOENT);
    std::string flags = dir.file("flags.conf");
    aam::player::test::writeText(flags, "byte-swap = maybe\n");
    CHECK(parse({"--config", flags}, o, rest, diag) == -EINVAL);
    CHECK(std::string(diag.text) == flags + ":1: byte-swap takes true or false, not 'maybe'");
}

TEST_CASE("options: every player option parses")
{
    PlayerOptions o;
    std::vector<std::string> rest;
    Diagnostic diag;
    REQUIRE(parse({"--frames", "60", "--timeout", "2.5", "--script", "s.txt", "--interpolation", "linear",
                   "--osc-bind", "0.0.0.0", "--smoothing", "0", "--display", "fbdev:/tmp/fb", "--fb-mode",
                   "320x240-16", "--fb-channels", "r:0/5,g:5/6,b:11/5", "--drm-connector", "SPI-1", "--drm-mode",
                   "320x240", "--on-stop", "keep", "--background", "#102030", "--margin", "0.1", "--test-pattern",
                   "--pace", "false", "-v", "-v"},
                  o, rest, diag) == 0);
    CHECK(rest.empty());
    CHECK(o.frames == 60);
    CHECK(o.timeout == 2.5);
    CHECK(o.script == "s.txt");
    CHECK(o.interpolation == Interpolation::Linear);
    CHECK(o.oscBind == "0.0.0.0");
    CHECK(o.smoothing == 0.0);
    CHECK(o.haveFbMode);
    CHECK(o.fbMode.width == 320);
    CHECK(o.fbMode.height == 240);
    CHECK(o.fbMode.bitsPerPixel == 16);
    CHECK(o.fbMode.red.offset == 0);
    CHECK(o.fbMode.blue.offset == 11);
    // The other order: channels first, then the mode.
    PlayerOptions reversed;
    REQUIRE(parse({"--fb-channels", "r:0/8,g:8/8,b:16/8", "--fb-mode", "64x32-32"}, reversed, rest, diag) == 0);
    CHECK(reversed.fbMode.bitsPerPixel == 32);
    CHECK(reversed.fbMode.red.offset == 0);
    CHECK(reversed.fbMode.blue.offset == 16);
    CHECK(reversed.fbMode.blue.length == 8);
    CHECK(o.drmConnector == "SPI-1");
    CHECK(o.drmWidth == 320);
    CHECK(o.onStop == StopAction::Keep);
    CHECK(o.background.r == 0x10);
    CHECK(o.background.b == 0x30);
    CHECK(o.margin == 0.1);
    CHECK(o.testPattern);
    CHECK_FALSE(o.pace);
    CHECK(o.paceGiven);
    CHECK(o.verbose == 2);
    CHECK(std::string(playerOptionsHelp()).find("--osc-port") != std::string::npos);
}

TEST_CASE("firmware-config: the default player config parses and hands the model on")
{
    std::string root = std::filesystem::path(AAM_DATA_DIR).parent_path().string();
    std::string conf = root + "/firmware-config/aam-play.conf";
    PlayerOptions o;
    std::vector<std::string> rest;
    Diagnostic diag;
    REQUIRE(parse({"--config", conf, "--display", "none"}, o, rest, diag) == 0);
    CHECK(o.display == DisplayKind::None);  // the command line wins
    CHECK(o.oscInput);
    CHECK(o.oscBind == "127.0.0.1");
    // The README's call reaches the board: the stream on port 9100 of every address, heard from
    // the senders the unit's IPAddressAllow= lets through (localhost, link-local, private).
    CHECK(o.streamInput);
    CHECK(o.streamPort == 9100);
    CHECK(o.streamBind == "0.0.0.0");
    CHECK(std::string(o.streamAllow.text()) == "local");
    CHECK(o.script == "/etc/aam-avatar/idle.script");
    CHECK(rest == std::vector<std::string>{"--model=/var/lib/aam-play/face.aamq"});
    REQUIRE(parse({"--config", conf}, o, rest, diag) == 0);
    CHECK(o.display == DisplayKind::Fbdev);
    CHECK(o.displayPath == "/dev/fb0");
}

TEST_CASE("options: the avatar stream input, its bind address and pose rule")
{
    PlayerOptions o;
    std::vector<std::string> rest;
    Diagnostic diag;
    REQUIRE(parse({"--input", "stream:9100,osc", "--stream-bind", "0.0.0.0", "--stream-pose", "fill"}, o, rest, diag) == 0);
    CHECK(o.streamInput);
    CHECK(o.streamPort == 9100);
    CHECK(o.oscInput);
    CHECK_FALSE(o.stdinInput);
    CHECK(o.streamBind == "0.0.0.0");
    CHECK(o.streamPose == StreamPose::Fill);
    CHECK(rest.empty());

    PlayerOptions d;
    REQUIRE(parse({"--input", "stdin"}, d, rest, diag) == 0);
    CHECK_FALSE(d.streamInput);
    CHECK(d.streamBind == "0.0.0.0");  // all of the board's addresses, senders from `local` only
    CHECK(std::string(d.streamAllow.text()) == "local");
    CHECK(d.oscBind == "127.0.0.1");  // OSC stays on the board unless asked
    CHECK(std::string(d.oscAllow.text()) == "local");
    CHECK(d.streamPose == StreamPose::Auto);
    REQUIRE(parse({"--stream-pose", "map"}, d, rest, diag) == 0);
    CHECK(d.streamPose == StreamPose::Map);

    for (const char* bad : {"stream:", "stream:x", "stream:70000", "stream"}) {
        PlayerOptions b;
        INFO(bad);
        CHECK(parse({"--input", bad}, b, rest, diag) < 0);
        CHECK(std::string(diag.text).find("stream:PORT") != std::string::npos);
    }
    PlayerOptions b;
    CHECK(parse({"--stream-pose", "up"}, b, rest, diag) < 0);
    CHECK(std::string(diag.text).find("map or fill") != std::string::npos);
}

namespace {
std::uint32_t addr(const char* text)
{
    in_addr a{};
    REQUIRE(inet_pton(AF_INET, text, &a) == 1);
    return a.s_addr;
}
}  // namespace

TEST_CASE("options: --stream-allow and --osc-allow name the senders heard")
{
    SenderAllow local;  // the default
    CHECK(std::string(local.text()) == "local");
    for (const char* yes : {"127.0.0.1", "127.255.0.9", "169.254.10.20", "10.200.7.1", "172.16.0.1", "172.31.255.254",
                            "192.168.1.20"})
        CHECK(local.allows(addr(yes)));
    for (const char* no : {"198.51.100.1", "203.0.113.9", "8.8.8.8", "172.32.0.1", "172.15.255.255", "100.64.0.1",
                           "192.169.0.1", "11.0.0.1", "0.0.0.0"})
        CHECK_FALSE(local.allows(addr(no)));
    CHECK_FALSE(local.allowsAny());

    SenderAllow a;
    REQUIRE(a.parse("localhost, 198.51.100.0/24 ,203.0.113.7"));
    CHECK(a.allows(addr("127.0.0.1")));
    CHECK(a.allows(addr("198.51.100.200")));
    CHECK(a.allows(addr("203.0.113.7")));
    CHECK_FALSE(a.allows(addr("203.0.113.8")));
    CHECK_FALSE(a.allows(addr("192.168.1.20")));
    REQUIRE(a.parse("any"));
    CHECK(a.allowsAny());
    CHECK(a.allows(addr("8.8.8.8")));
    REQUIRE(a.parse("private,link-local"));
    CHECK(a.allows(addr("172.20.1.1")));
    CHECK(a.allows(addr("169.254.1.1")));
    CHECK_FALSE(a.allows(addr("127.0.0.1")));
    // Bad lists are refused and leave the list as it was.
    for (const char* bad : {"", "lan", "10.0.0.0/33", "10.0.0/8", "10.0.0.0/", "10.0.0.0/8x", "local,", ",local",
                            "host.example", "::1", "10.0.0.0/-1"})
        CHECK_FALSE(a.parse(bad));
    CHECK(std::string(a.text()) == "private,link-local");

    PlayerOptions o;
    std::vector<std::string> rest;
    Diagnostic diag;
    REQUIRE(parse({"--input", "stream:9100,osc", "--stream-allow", "192.168.1.0/24", "--osc-allow", "any"}, o, rest,
                  diag) == 0);
    CHECK(o.streamAllow.allows(addr("192.168.1.9")));
    CHECK_FALSE(o.streamAllow.allows(addr("127.0.0.1")));
    CHECK(o.oscAllow.allowsAny());
    CHECK(parse({"--stream-allow", "everyone"}, o, rest, diag) < 0);
    CHECK(std::string(diag.text).find("bad value 'everyone' for stream-allow (expected any, local,") !=
          std::string::npos);
    CHECK(parse({"--osc-allow", "10.0.0.0/40"}, o, rest, diag) < 0);
}
