// `aam annotate --model`: a model trained on the bundled Cootes photos gives the start shape.
#include "annotate_fixture.h"

#include "aam_model.h"
#include "dataset.h"
#include "trainer.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

using namespace annotate_test;
using namespace aam::annotate;

namespace {

// A small grey model of the 18 Cootes training photos, saved in `dir`.
std::string trainSmallModel(const fs::path& dir)
{
    auto images = aam::readDataset({(dataDir() / "cootes" / "train").string()}, true);
    aam::TrainOptions options;
    options.face_width = 40;  // a small reference frame keeps training quick
    aam::TrainReport report;
    const aam::AamModel model = aam::train(images, options, report);
    const std::string path = (dir / "cootes.aam").string();
    aam::saveModel(path, model);
    return path;
}

}  // namespace

TEST_CASE("annotate --model starts from the model's mean shape", "[annotate][model]")
{
    TempDir tmp;
    const std::string model_path = trainSmallModel(tmp.path);
    const aam::AamModel model = aam::loadModel(model_path);

    const LandmarkTemplate t = templateForModel(model_path, "");
    CHECK(t.name == "cootes58");
    const aam::Shape expected = toUnitBox(model.frame.mean_shape, "model");
    REQUIRE(t.mean_shape.size() == expected.size());
    CHECK((t.mean_shape - expected).cwiseAbs().maxCoeff() < 1e-12);
    // The model's mean differs from the built-in one (it is Procrustes-aligned), yet is alike.
    const aam::Shape builtin = builtinTemplate("cootes58").mean_shape;
    const double rms = std::sqrt((t.mean_shape - builtin).squaredNorm() / 58);
    CHECK(rms > 1e-4);
    CHECK(rms < 0.05);

    // The server hands that shape to the page.
    TempDir photos;
    fs::copy_file(dataDir() / "cootes" / "test" / "107_0782.png", photos.path / "107_0782.png");
    ServerOptions o;
    o.dir = photos.path;
    o.landmark_template = t;
    o.start_shape_source = "model cootes.aam";
    o.web_dir = findWebDir({});
    AnnotateServer server(std::move(o));
    const int port = server.bind();
    std::thread run([&] { server.run(); });
    httplib::Client cli("127.0.0.1", port);
    auto res = cli.Get("/api/template");
    server.stop();
    run.join();
    REQUIRE(res);
    const nlohmann::json sent = nlohmann::json::parse(res->body);
    CHECK(sent["start_shape_source"] == "model cootes.aam");
    REQUIRE(sent["mean_shape"].size() == 58);
    for (int i = 0; i < 58; ++i) {
        CHECK(sent["mean_shape"][std::size_t(i)][0].get<double>() == Approx(expected[2 * i]));
        CHECK(sent["mean_shape"][std::size_t(i)][1].get<double>() == Approx(expected[2 * i + 1]));
    }

    // A template with another point count is refused, naming the model file.
    CHECK_THROWS_WITH(templateForModel(model_path, "ibug68"),
                      Catch::Contains(model_path) && Catch::Contains("the model has 58 points"));
    // So is a file that is not a model.
    std::ofstream(tmp.path / "junk.aam") << "not a model";
    CHECK_THROWS_WITH(templateForModel((tmp.path / "junk.aam").string(), ""), Catch::Contains("junk.aam"));
}
