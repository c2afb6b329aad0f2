// franck's 20 marked video frames trained into a model that keeps the 3D shape of their marks
// (the views `aam train --3d` takes without --3d-from) and c's change with their angles, for the tests of the 3D shape, the fit's
// 2D+3D constraint and the head at a pose. Built from the bundled data each time it is called:
// the callers cache it.
#pragma once

#include "aam_model.h"
#include "expression_apart.h"
#include "model3d.h"
#include "test_support.h"

#include <vector>

namespace aam::test {

// `options` without a mesh get franck's own (data/video/franck/triangles.txt).
inline AamModel franckWithShape3d(TrainOptions options)
{
    const std::vector<AnnotatedImage> images = readDataset({dataPath("video/franck/train")}, true);
    if (options.mesh_path.empty())
        options.mesh_path = dataPath("video/franck/triangles.txt");
    TrainReport report;
    AamModel model = train(images, options, report);
    pose3d::ViewSource photos{"training photos", {}};
    for (const AnnotatedImage& image : images)
        photos.views.push_back(image.points);
    model.shape3d = pose3d::buildShape3dModel(model, {photos});
    model.shape3d.c_per_degree = pose3d::fitCByAngles(model, photos.views).per_degree;  // as aam train --3d
    return model;
}

}  // namespace aam::test
