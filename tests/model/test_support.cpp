#include "test_support.h"

#include <cstdlib>
#include <fstream>
#include <map>
#include <stdexcept>

namespace aam::test {

TempDir::TempDir()
{
    std::string pattern = (std::filesystem::temp_directory_path() / "aam-test-XXXXXX").string();
    if (!::mkdtemp(pattern.data()))
        throw std::runtime_error("mkdtemp failed");
    root_ = pattern;
}

TempDir::~TempDir()
{
    std::error_code ec;
    std::filesystem::permissions(root_, std::filesystem::perms::owner_all, std::filesystem::perm_options::add, ec);
    std::filesystem::remove_all(root_, ec);
}

std::string TempDir::write(const std::string& name, const std::string& text) const
{
    std::ofstream(path(name), std::ios::binary) << text;
    return path(name);
}

const std::vector<AnnotatedImage>& cootesTrain()
{
    static const auto set = readDataset({dataPath("cootes/train")}, true);
    return set;
}

const std::vector<AnnotatedImage>& cootesTest()
{
    static const auto set = readDataset({dataPath("cootes/test")}, true);
    return set;
}

const AamModel& cootesModel(bool color, double share)
{
    static std::map<std::pair<bool, double>, AamModel> cache;
    auto key = std::make_pair(color, share);
    auto it = cache.find(key);
    if (it == cache.end()) {
        TrainOptions options;
        options.color = color;
        options.shape_modes.share = options.texture_modes.share = options.appearance_modes.share = share;
        TrainReport report;
        it = cache.emplace(key, train(cootesTrain(), options, report)).first;
    }
    return it->second;
}

void copyAnnotated(const AnnotatedImage& a, const std::string& dir)
{
    namespace fs = std::filesystem;
    fs::copy_file(a.image_path, fs::path(dir) / fs::path(a.image_path).filename(),
                  fs::copy_options::overwrite_existing);
    fs::copy_file(a.landmark_path, fs::path(dir) / fs::path(a.landmark_path).filename(),
                  fs::copy_options::overwrite_existing);
}

}  // namespace aam::test
