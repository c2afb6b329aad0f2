#include "test_util.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdlib>
#include <fcntl.h>
#include <fstream>
#include <limits>
#include <map>
#include <spawn.h>
#include <sstream>
#include <stdexcept>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace aam::capture::test {

const std::vector<std::string> kFranckFiles = {"franck_01829.jpg", "franck_02045.jpg", "franck_02159.jpg",
                                               "franck_02221.jpg"};

TempDir::TempDir()
{
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base && *base ? base : "/tmp") + "/aam-capture-test-XXXXXX";
    if (!mkdtemp(pattern.data()))
        throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
}

TempDir::~TempDir()
{
    std::error_code ignored;
    std::filesystem::permissions(path_, std::filesystem::perms::owner_all, ignored);
    std::filesystem::remove_all(path_, ignored);
}

std::string slurp(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

RunResult run(const std::string& program, const std::vector<std::string>& args, const Environment& extra)
{
    TempDir outputs;
    const std::string outPath = outputs / "stdout", errPath = outputs / "stderr";
    std::map<std::string, std::string> env;
    for (char** e = environ; *e; ++e) {
        const std::string entry = *e;
        const std::size_t eq = entry.find('=');
        env[entry.substr(0, eq)] = eq == std::string::npos ? "" : entry.substr(eq + 1);
    }
    for (const auto& [key, value] : extra)
        env[key] = value;
    std::vector<std::string> envStrings;
    for (const auto& [key, value] : env)
        envStrings.push_back(key + "=" + value);
    std::vector<char*> envp, argv;
    for (auto& s : envStrings)
        envp.push_back(s.data());
    envp.push_back(nullptr);
    std::vector<std::string> all = {program};
    all.insert(all.end(), args.begin(), args.end());
    for (auto& s : all)
        argv.push_back(s.data());
    argv.push_back(nullptr);

    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = -1;
    const int spawned = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    if (spawned != 0)
        throw std::runtime_error("cannot start " + program);
    int status = 0;
    waitpid(pid, &status, 0);
    RunResult result;
    result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    result.out = slurp(outPath);
    result.err = slurp(errPath);
    return result;
}

RunResult runCapture(const std::vector<std::string>& args, const Environment& extra)
{
    return run(AAM_CAPTURE_PROGRAM, args, extra);
}

RunResult runCaptureOnFakeDevice(const std::string& device, const std::string& recording, const std::string& faults,
                                 const std::vector<std::string>& args, const Environment& extra)
{
    Environment env = {{"LD_PRELOAD", AAM_FAKE_V4L2_LIBRARY},
                       {"AAM_FAKE_V4L2_DEVICE", device},
                       {"AAM_FAKE_V4L2_RECORDING", recording},
                       {"AAM_FAKE_V4L2_FAULTS", faults}};
    // Under AddressSanitizer the preloaded shim comes before the sanitizer runtime: allow it.
    const char* asan = std::getenv("ASAN_OPTIONS");
    env.push_back({"ASAN_OPTIONS", std::string(asan ? asan : "") + (asan && *asan ? ":" : "") + "verify_asan_link_order=0"});
    env.insert(env.end(), extra.begin(), extra.end());
    return runCapture(args, env);
}

std::vector<ManifestRow> readManifest(const std::string& dir)
{
    std::ifstream in(dir + "/manifest.csv");
    if (!in)
        throw std::runtime_error(dir + "/manifest.csv: missing");
    std::string line;
    std::getline(in, line);
    if (line != "file,sequence,timestamp_ns,source_format,width,height,channels")
        throw std::runtime_error(dir + "/manifest.csv: unexpected header " + line);
    std::vector<ManifestRow> rows;
    while (std::getline(in, line)) {
        std::istringstream fields(line);
        std::string f[7];
        for (auto& field : f)
            std::getline(fields, field, ',');
        rows.push_back({f[0], unsigned(std::stoul(f[1])), std::stoull(f[2]), f[3], std::stoi(f[4]), std::stoi(f[5]),
                        std::stoi(f[6])});
    }
    return rows;
}

std::string fixture(const std::string& name)
{
    return std::string(AAM_CAPTURE_FIXTURES) + "/" + name;
}

std::vector<cv::Mat> franckSources(int width, int height)
{
    std::vector<cv::Mat> frames;
    for (const auto& name : kFranckFiles) {
        const cv::Mat bgr = cv::imread(std::string(AAM_DATA_DIR) + "/franck/" + name, cv::IMREAD_COLOR);
        if (bgr.empty())
            throw std::runtime_error("cannot read " + name);
        cv::Mat small, rgb;
        cv::resize(bgr, small, cv::Size(width, height), 0, 0, cv::INTER_AREA);
        cv::cvtColor(small, rgb, cv::COLOR_BGR2RGB);
        frames.push_back(rgb);
    }
    return frames;
}

double psnr(const cv::Mat& a, const cv::Mat& b)
{
    if (a.size() != b.size() || a.type() != b.type())
        throw std::runtime_error("psnr: images differ in size or type");
    const double norm = cv::norm(a, b, cv::NORM_L2SQR);
    if (norm == 0)
        return std::numeric_limits<double>::infinity();
    const double mse = norm / (double(a.total()) * a.channels());
    return 10 * std::log10(255.0 * 255.0 / mse);
}

cv::Mat readImage(const std::string& path)
{
    const cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (image.empty())
        throw std::runtime_error("cannot read " + path);
    if (image.channels() == 1)
        return image;
    cv::Mat rgb;
    cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
    return rgb;
}

std::vector<std::uint8_t> readBytes(const std::string& path)
{
    const std::string text = slurp(path);
    return {text.begin(), text.end()};
}

void writeBytes(const std::string& path, const std::vector<std::uint8_t>& bytes)
{
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

std::vector<std::string> temporaries(const std::string& dir)
{
    std::vector<std::string> found;
    for (const auto& entry : std::filesystem::directory_iterator(dir))
        if (entry.path().filename().string().find(".tmp-") != std::string::npos)
            found.push_back(entry.path().filename().string());
    return found;
}

}  // namespace aam::capture::test
