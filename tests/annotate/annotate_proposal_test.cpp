// Proposals and the states around them, through the server's API on bundled photos: fitting a
// model file (automatic, from a box, from points with some fixed), train as you go, implausible
// shapes, drafts that would shadow a saved file, revert to saved, the favicon.
#include "annotate_fixture.h"

#include "aam_model.h"
#include "dataset.h"
#include "fit_model.h"
#include "landmarks.h"
#include "trainer.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>

using namespace annotate_test;
using nlohmann::json;

namespace {


aam::Shape truthOf(const std::string& part, const std::string& stem)
{
    return aam::readPts((dataDir() / "cootes" / part / (stem + ".pts")).string());
}

double meanError(const aam::Shape& a, const aam::Shape& b, const std::vector<int>& skip = {})
{
    double sum = 0;
    int n = 0;
    for (int k = 0; k < aam::pointCount(a); ++k) {
        if (std::find(skip.begin(), skip.end(), k) != skip.end())
            continue;
        sum += std::hypot(a[2 * k] - b[2 * k], a[2 * k + 1] - b[2 * k + 1]);
        ++n;
    }
    return sum / n;
}

// A server on `dir` (optionally with a model file), run on a thread.
struct ProposalServer {
    std::unique_ptr<aam::annotate::AnnotateServer> server;
    std::thread thread;
    int port = 0;
    ProposalServer(const fs::path& dir, const std::string& model_path, int bootstrap = 5)
    {
        aam::annotate::ServerOptions o;
        o.dir = dir;
        o.landmark_template = aam::annotate::resolveTemplate("cootes58");
        o.web_dir = aam::annotate::findWebDir({});
        o.model_path = model_path;
        o.bootstrap = bootstrap;
        server = std::make_unique<aam::annotate::AnnotateServer>(std::move(o));
        port = server->bind();
        thread = std::thread([this] { server->run(); });
        for (int i = 0; i < 500 && !server->running(); ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ~ProposalServer()
    {
        server->stop();
        thread.join();
    }
    httplib::Client client() const
    {
        httplib::Client c("127.0.0.1", port);
        c.set_read_timeout(60, 0);
        return c;
    }
};

json bodyOf(const httplib::Result& res, int status = 200)
{
    REQUIRE(res);
    INFO(res->body);
    REQUIRE(res->status == status);
    return json::parse(res->body);
}

// A model of the 18 Cootes training photos (the held-out test photos are fitted).
std::string cootesModel(const fs::path& dir)
{
    auto images = aam::readDataset({(dataDir() / "cootes" / "train").string()}, true);
    aam::TrainReport report;
    const aam::AamModel model = aam::train(images, aam::TrainOptions{}, report);
    const std::string path = (dir / "cootes.aam").string();
    aam::saveModel(path, model);
    return path;
}

}  // namespace

TEST_CASE("annotate --model proposes points by fitting: automatic, from a box, from points with some fixed",
          "[annotate][proposal]")
{
    TempDir tmp;
    const std::string model = cootesModel(tmp.path);
    const fs::path photos = tmp.path / "photos";
    fs::create_directories(photos);
    fs::copy_file(dataDir() / "cootes" / "test" / "107_0782.png", photos / "107_0782.png");
    const aam::Shape truth = truthOf("test", "107_0782");
    ProposalServer s(photos, model);
    auto c = s.client();

    const json m = bodyOf(c.Get("/api/model"));
    CHECK(m["has_model"] == true);
    CHECK(m["source"] == "model cootes.aam");
    CHECK(m["photos"] == 0);

    // Automatic: the photo opens with the fit (no photo before it is marked).
    const json automatic = bodyOf(c.Post("/api/fit/107_0782.png", "{}", kJson));
    CHECK(automatic["start"] == "automatic");
    CHECK(automatic["converged"] == true);
    CHECK(automatic["confidence"] == "good");
    CHECK(automatic["model"]["source"] == "model cootes.aam");
    const double automatic_px = meanError(shapeOf(automatic["points"]), truth);
    INFO("automatic " << automatic_px << " px");
    CHECK(automatic_px < 5.0);  // docs/fitting.md: 3.77 px over the 4 held-out photos

    // From a box around the marks: the same face.
    const cv::Rect2d box = aam::fit::boundingBox(truth);
    const json boxed = bodyOf(c.Post("/api/fit/107_0782.png",
                                     json{{"start", "box"}, {"box", {box.x, box.y, box.width, box.height}}}.dump(), kJson));
    CHECK(meanError(shapeOf(boxed["points"]), truth) < 5.0);

    // From a poor start (the marks moved 25 px right and 15 down): the fit alone stays off;
    // with five points fixed where they belong (eye corners, mouth corners, chin) the others
    // follow them.
    aam::Shape poor = truth;
    for (int k = 0; k < 58; ++k) {
        poor[2 * k] += 25;
        poor[2 * k + 1] += 15;
    }
    json request = {{"start", "points"}, {"points", pointsJson(poor)}};
    const json unfixed = bodyOf(c.Post("/api/fit/107_0782.png", request.dump(), kJson));
    const std::vector<int> fixed = {10, 25, 37, 41, 51};
    aam::Shape with_fixed = poor;
    for (int k : fixed) {
        with_fixed[2 * k] = truth[2 * k];
        with_fixed[2 * k + 1] = truth[2 * k + 1];
    }
    request = {{"start", "points"}, {"points", pointsJson(with_fixed)}, {"fixed", fixed}};
    const json refit = bodyOf(c.Post("/api/fit/107_0782.png", request.dump(), kJson));
    const aam::Shape refitted = shapeOf(refit["points"]);
    const double unfixed_px = meanError(shapeOf(unfixed["points"]), truth, fixed);
    const double fixed_px = meanError(refitted, truth, fixed);
    INFO("others: " << unfixed_px << " px without fixed points, " << fixed_px << " px with five");
    for (int k : fixed) {
        CHECK(refitted[2 * k] == Approx(truth[2 * k]).margin(1e-6));
        CHECK(refitted[2 * k + 1] == Approx(truth[2 * k + 1]).margin(1e-6));
    }
    CHECK(fixed_px < unfixed_px);

    // Only some points placed, a few of them fixed: the rest are placed by the model.
    json partial = json::array();
    for (int k = 0; k < 58; ++k)
        partial.push_back(std::find(fixed.begin(), fixed.end(), k) != fixed.end() ? json{truth[2 * k], truth[2 * k + 1]}
                                                                                   : json(nullptr));
    const json filled = bodyOf(c.Post("/api/fit/107_0782.png",
                                      json{{"start", "points"}, {"points", partial}, {"fixed", fixed}}.dump(), kJson));
    const double filled_px = meanError(shapeOf(filled["points"]), truth, fixed);
    INFO("five points placed, the rest by the model and the fit: " << filled_px << " px");
    CHECK(filled_px < 5.0);

    // Refused requests.
    for (const std::string& bad : std::vector<std::string>{"[]", "{\"start\": \"elsewhere\"}", "{\"start\": \"box\", \"box\": [1, 2]}",
                                  "{\"start\": \"points\", \"points\": [[1, 2]]}", "not json",
                                  "{\"start\": \"points\", \"points\": " + pointsJson(truth).dump() + ", \"fixed\": [58]}",
                                  "{\"start\": \"previous\"}"}) {
        INFO(bad);
        auto res = c.Post("/api/fit/107_0782.png", bad, kJson);
        REQUIRE(res);
        CHECK((res->status == 400 || res->status == 409));
    }

    // Three fixed points in one place give the model nothing to stand on: a clear 400 (it was
    // a 500 from deep in the solver).
    json stacked = json::array();
    for (int k = 0; k < 58; ++k)
        stacked.push_back(k < 3 ? json{300.0, 200.0} : json(nullptr));
    auto same_place = c.Post("/api/fit/107_0782.png",
                             json{{"start", "points"}, {"points", stacked}, {"fixed", {0, 1, 2}}}.dump(), kJson);
    REQUIRE(same_place);
    INFO(same_place->body);
    CHECK(same_place->status == 400);
    CHECK(json::parse(same_place->body).value("error", "").find("place") != std::string::npos);
}

TEST_CASE("annotate trains as you go: no model until K photos are marked, then one of them", "[annotate][proposal]")
{
    TempDir tmp;
    const fs::path photos = tmp.path / "photos";
    fs::create_directories(photos);
    const std::vector<std::string> stems = {"107_0764", "107_0766", "107_0779", "107_0780"};
    for (const auto& stem : stems)
        fs::copy_file(dataDir() / "cootes" / "train" / (stem + ".png"), photos / (stem + ".png"));
    ProposalServer s(photos, "", 3);
    auto c = s.client();
    CHECK(bodyOf(c.Get("/api/model"))["has_model"] == false);
    CHECK(bodyOf(c.Post("/api/fit/107_0780.png", "{}", kJson), 409)["error"].get<std::string>().find("3 photos") !=
          std::string::npos);
    for (int i = 0; i < 3; ++i) {
        const json saved = bodyOf(c.Put("/api/points/" + stems[std::size_t(i)] + ".png",
                                        json{{"points", pointsJson(truthOf("train", stems[std::size_t(i)]))}}.dump(), kJson));
        CHECK(saved["state"] == "done");
    }
    // The save is answered while the model trains; other requests too.
    CHECK(bodyOf(c.Get("/api/images")).size() == 4);
    s.server->waitForTraining();
    const json m = bodyOf(c.Get("/api/model"));
    CHECK(m["has_model"] == true);
    CHECK(m["photos"] == 3);
    CHECK(m["marked"] == 3);
    CHECK(m["source"] == "trained on 3 marked photos");
    const json p = bodyOf(c.Post("/api/fit/107_0780.png", "{}", kJson));
    CHECK(p["model"]["photos"] == 3);
    CHECK(p["start"] == "previous 107_0779.png");
    // A model of 3 photos is rough: still closer than the box start (10.8 px median).
    CHECK(meanError(shapeOf(p["points"]), truthOf("train", "107_0780")) < 10.0);
}

TEST_CASE("annotate flags a shape in another scheme's order as implausible, not done", "[annotate][shape]")
{
    AnnotateFixture f;
    auto c = f.client();
    // IMM's own 58-point order against cootes58: the right count, every point inside the photo.
    fs::copy_file(dataDir() / "imm" / "09-1m.pts", f.photos / "107_0764.pts");
    json list = bodyOf(c.Get("/api/images"));
    CHECK(list[0]["state"] == "implausible");
    CHECK(list[1]["state"] == "done");
    const json imm = bodyOf(c.Get("/api/points/107_0764.png"));
    CHECK(imm["implausible"] == true);
    CHECK(imm["shape_distance"].get<double>() > 0.9);
    CHECK(imm["note"].get<std::string>().find("does not look like a face") != std::string::npos);
    const json real = bodyOf(c.Get("/api/points/107_0766.png"));
    CHECK(real["implausible"] == false);
    CHECK(real["shape_distance"].get<double>() < 0.16);

    // Saving the real points in reverse order is a tangle too.
    aam::Shape truth = truthOf("train", "107_0764"), reversed = truth;
    for (int k = 0; k < 58; ++k) {
        reversed[2 * k] = truth[2 * (57 - k)];
        reversed[2 * k + 1] = truth[2 * (57 - k) + 1];
    }
    CHECK(bodyOf(c.Put("/api/points/107_0764.png", json{{"points", pointsJson(reversed)}}.dump(), kJson))["state"] ==
          "implausible");
    CHECK(bodyOf(c.Put("/api/points/107_0764.png", json{{"points", pointsJson(truth)}}.dump(), kJson))["state"] == "done");
}

TEST_CASE("annotate drafts never shadow a saved file silently, and revert to saved drops the draft", "[annotate][draft]")
{
    AnnotateFixture f;
    auto c = f.client();
    const fs::path draft = f.photos / ".aam-annotate" / "107_0766.png.json";
    const aam::Shape saved = truthOf("train", "107_0766");
    json moved = pointsJson(saved);
    moved[3][0] = moved[3][0].get<double>() + 5;

    // A draft over the saved .pts is shown with a note saying so.
    CHECK(bodyOf(c.Put("/api/draft/107_0766.png", json{{"points", moved}}.dump(), kJson))["state"] == "partial");
    json loaded = bodyOf(c.Get("/api/points/107_0766.png"));
    CHECK(loaded["source"] == "draft");
    CHECK(loaded["has_saved"] == true);
    CHECK(loaded["note"].get<std::string>().find("not the saved .pts") != std::string::npos);

    // Revert to saved.
    const json reverted = bodyOf(c.Delete("/api/draft/107_0766.png", "", kJson));
    CHECK(reverted["state"] == "done");
    CHECK(shapeOf(reverted["points"]) == saved);
    CHECK_FALSE(fs::exists(draft));

    // A draft equal to the saved points (an edit undone) is no draft.
    CHECK(bodyOf(c.Put("/api/draft/107_0766.png", json{{"points", pointsJson(saved)}}.dump(), kJson))["state"] == "done");
    CHECK_FALSE(fs::exists(draft));
    // Nor one with nothing placed on a photo with no points (fit, then undo).
    json empty = json::array();
    for (int k = 0; k < 58; ++k)
        empty.push_back(nullptr);
    CHECK(bodyOf(c.Put("/api/draft/107_0764.png", json{{"points", empty}}.dump(), kJson))["state"] == "none");
    CHECK_FALSE(fs::exists(f.photos / ".aam-annotate" / "107_0764.png.json"));
    CHECK(bodyOf(c.Get("/api/images"))[0]["state"] == "none");

    // A draft older than the .pts (saved since by another page or program) is set aside.
    CHECK(bodyOf(c.Put("/api/draft/107_0766.png", json{{"points", moved}}.dump(), kJson))["state"] == "partial");
    fs::last_write_time(draft, fs::last_write_time(f.photos / "107_0766.pts") - std::chrono::hours(1));
    loaded = bodyOf(c.Get("/api/points/107_0766.png"));
    CHECK(loaded["source"] == "pts");
    CHECK(shapeOf(loaded["points"]) == saved);
    CHECK(loaded["note"].get<std::string>().find("older unsaved draft is set aside") != std::string::npos);
    CHECK(bodyOf(c.Get("/api/images"))[1]["state"] == "done");
}

TEST_CASE("annotate serves /favicon.ico", "[annotate]")
{
    AnnotateFixture f;
    auto res = f.client().Get("/favicon.ico");
    REQUIRE(res);
    CHECK(res->status == 200);
    CHECK(res->get_header_value("Content-Type") == "image/svg+xml");
    CHECK(res->body.find("<svg") == 0);
}
