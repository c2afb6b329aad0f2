// End to end, as a user runs it: train on the bundled photos, store a named expression, export
// for the device, play a keyframe script at 30 fps for 2 s with aam-play, and check the frames at
// the keyframes against the float reference renderer (aam render) of the same c.
#include "test_support.h"

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace fs = std::filesystem;
using aam::test::dataPath;

namespace {

// Runs a command; its output goes to `output` (default: discarded).
void run(const std::string& command, const std::string& output = "/dev/null")
{
    INFO(command);
    REQUIRE(std::system((command + " > " + output + " 2>/dev/null").c_str()) == 0);
}

double psnr(const cv::Mat& a, const cv::Mat& b)
{
    REQUIRE(a.size() == b.size());
    REQUIRE(a.type() == b.type());
    double mse = cv::norm(a, b, cv::NORM_L2SQR) / double(a.total() * a.channels());
    return mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : 99.0;
}

}  // namespace

TEST_CASE("aam-play at 30 fps for 2 s writes 60 frames whose keyframes match aam render", "[play][e2e]")
{
    aam::test::TempDir dir;
    const std::string aam = AAM_TOOL, play = AAM_PLAY_TOOL;
    const std::string model = dir.path("face.aam"), device = dir.path("face.aamq");
    run(aam + " train " + dataPath("cootes/train") + " --color -q -o " + model);
    run(aam + " expression add " + model + " surprise " + dataPath("cootes/test/107_0788.png") + " " +
        dataPath("cootes/test/107_0788.pts"));
    run(aam + " export " + model + " -o " + device);
    std::ofstream(dir.path("show.script")) << "# neutral, then surprise at 1 s, back by 2 s\n"
                                              "0.0 neutral\n1.0 surprise 1.0\n2.0 neutral\n";
    fs::create_directories(dir.path("frames"));
    run(play + " --model " + device + " --script " + dir.path("show.script") + " --fps 30 --timeout 2 --size 240x240" +
        " --format rgb888 -o " + dir.path("frames") + "/");
    std::size_t frames = std::distance(fs::directory_iterator(dir.path("frames")), fs::directory_iterator{});
    CHECK(frames == 60);

    // The float renders of the keyframes' c: the mean face, and the stored expression.
    run(aam + " render " + model + " --params 0 --size 240x240 -o " + dir.path("neutral.png"));
    std::string list_file = dir.path("expressions.txt");
    run(aam + " expression list " + model, list_file);
    std::ifstream list(list_file);
    std::string name, values;
    list >> name >> values;
    REQUIRE(name == "surprise");
    run(aam + " render " + model + " --params " + values + " --size 240x240 -o " + dir.path("surprise.png"));

    cv::Mat frame1 = cv::imread(dir.path("frames/000001.png")), frame31 = cv::imread(dir.path("frames/000031.png"));
    cv::Mat frame16 = cv::imread(dir.path("frames/000016.png"));
    cv::Mat neutral = cv::imread(dir.path("neutral.png")), surprise = cv::imread(dir.path("surprise.png"));
    CHECK(psnr(frame1, neutral) > 40.0);
    CHECK(psnr(frame31, surprise) > 40.0);
    // Between keyframes the face is on its way: unlike either end.
    CHECK(psnr(frame16, neutral) < 35.0);
    CHECK(psnr(frame16, surprise) < 35.0);
}
