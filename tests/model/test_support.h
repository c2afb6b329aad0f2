// Shared helpers of the trainer tests: the bundled data and temporary folders.
#pragma once

#include "dataset.h"
#include "trainer.h"

#include <filesystem>
#include <string>
#include <vector>

namespace aam::test {

inline std::string dataPath(const std::string& relative)
{
    return std::string(AAM_DATA_DIR) + "/" + relative;
}

// A fresh temporary folder, removed when the object goes.
class TempDir {
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    std::string path(const std::string& name = "") const { return (root_ / name).string(); }
    // Writes a text file and returns its path.
    std::string write(const std::string& name, const std::string& text) const;

private:
    std::filesystem::path root_;
};

// The bundled single-person set: 18 training photos and 4 held out.
const std::vector<AnnotatedImage>& cootesTrain();
const std::vector<AnnotatedImage>& cootesTest();

// A model of the training photos (cached per option set within one test program).
const AamModel& cootesModel(bool color = false, double share = 0.95);

// Copies an annotated photo (image and landmarks) into `dir`.
void copyAnnotated(const AnnotatedImage& a, const std::string& dir);

}  // namespace aam::test
