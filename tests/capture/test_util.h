// Helpers of the capture tests: temporary folders, running aam-capture as a child process
// (optionally under the fake V4L2 device), reading manifests, the franck source frames the
// fixtures were made from, and PSNR.
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace aam::capture::test {

class TempDir {
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::string& path() const { return path_; }
    std::string operator/(const std::string& name) const { return path_ + "/" + name; }

private:
    std::string path_;
};

struct RunResult {
    int exitCode = -1;
    std::string out, err;
};

using Environment = std::vector<std::pair<std::string, std::string>>;

// Runs `program args...` with the current environment plus `extra`, capturing both streams.
RunResult run(const std::string& program, const std::vector<std::string>& args, const Environment& extra = {});
// aam-capture with arguments.
RunResult runCapture(const std::vector<std::string>& args, const Environment& extra = {});
// aam-capture with the fake V4L2 device at `device` serving `recording`, with `faults`.
RunResult runCaptureOnFakeDevice(const std::string& device, const std::string& recording, const std::string& faults,
                                 const std::vector<std::string>& args, const Environment& extra = {});

struct ManifestRow {
    std::string file;
    unsigned sequence = 0;
    unsigned long long timestampNs = 0;
    std::string format;
    int width = 0, height = 0, channels = 0;
};
std::vector<ManifestRow> readManifest(const std::string& dir);

std::string fixture(const std::string& name);
// The franck photos the fixtures hold, in order, scaled as aam-capture-fixture scales them (RGB).
std::vector<cv::Mat> franckSources(int width = 160, int height = 128);
extern const std::vector<std::string> kFranckFiles;
// PSNR in dB of two 8-bit images of the same size and channels (infinity when equal).
double psnr(const cv::Mat& a, const cv::Mat& b);
// Reads a PNG or JPEG as RGB (3 channels) or grey (1 channel) as stored.
cv::Mat readImage(const std::string& path);
std::vector<std::uint8_t> readBytes(const std::string& path);
void writeBytes(const std::string& path, const std::vector<std::uint8_t>& bytes);
// Files whose name has ".tmp-" in it: what an interrupted atomic write would leave.
std::vector<std::string> temporaries(const std::string& dir);

}  // namespace aam::capture::test
