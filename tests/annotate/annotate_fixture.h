// A running annotator on a copy of bundled photos in a fresh temporary folder, for the tests.
#pragma once

#include "annotate_server.h"
#include "landmarks.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>

namespace annotate_test {

namespace fs = std::filesystem;

inline fs::path dataDir() { return fs::path(AAM_DATA_DIR); }

inline constexpr const char* kJson = "application/json";  // the API's content type

inline std::string fileText(const fs::path& p)
{
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// A temporary folder removed at the end of the test.
struct TempDir {
    fs::path path;
    TempDir()
    {
        std::random_device rd;
        path = fs::temp_directory_path() / ("aam-annotate-test-" + std::to_string(rd()) + std::to_string(rd()));
        fs::create_directories(path);
    }
    ~TempDir()
    {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};

// A shape as the API's "points" list, [[x, y], ...], and back.
inline nlohmann::json pointsJson(const aam::Shape& s)
{
    nlohmann::json list = nlohmann::json::array();
    for (int k = 0; k < aam::pointCount(s); ++k)
        list.push_back({s[2 * k], s[2 * k + 1]});
    return list;
}

inline aam::Shape shapeOf(const nlohmann::json& points)
{
    aam::Shape s(2 * Eigen::Index(points.size()));
    for (std::size_t k = 0; k < points.size(); ++k) {
        s[2 * Eigen::Index(k)] = points[k][0].get<double>();
        s[2 * Eigen::Index(k) + 1] = points[k][1].get<double>();
    }
    return s;
}

// Every file under a folder with its bytes: "nothing changed on disk" is this staying equal.
inline std::map<std::string, std::string> snapshot(const fs::path& root)
{
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
        if (e.is_symlink())
            files[fs::relative(e.path(), root).string()] = "-> " + fs::read_symlink(e.path()).string();
        else if (e.is_regular_file())
            files[fs::relative(e.path(), root).string()] = fileText(e.path());
        else
            files[fs::relative(e.path(), root).string() + "/"] = "";
    }
    return files;
}

// photos/: 107_0764.png (no points), 107_0766.png with its bundled .pts, notes.txt, and
// link_out.png, a symlink to a photo outside the folder (outside/secret.png).
struct AnnotateFixture {
    TempDir tmp;
    fs::path photos = tmp.path / "photos";
    fs::path outside = tmp.path / "outside";
    std::unique_ptr<aam::annotate::AnnotateServer> server;
    std::thread thread;
    int port = 0;

    explicit AnnotateFixture(std::size_t max_body = 64 * 1024, const std::string& template_name = "cootes58",
                             const std::string& bind = "127.0.0.1")
    {
        fs::create_directories(photos);
        fs::create_directories(outside);
        const fs::path train = dataDir() / "cootes" / "train";
        fs::copy_file(train / "107_0764.png", photos / "107_0764.png");
        fs::copy_file(train / "107_0766.png", photos / "107_0766.png");
        fs::copy_file(train / "107_0766.pts", photos / "107_0766.pts");
        fs::copy_file(train / "107_0779.png", outside / "secret.png");
        std::ofstream(photos / "notes.txt") << "not an image\n";
        fs::create_symlink(outside / "secret.png", photos / "link_out.png");
        start(max_body, template_name, bind);
    }

    void start(std::size_t max_body, const std::string& template_name, const std::string& bind = "127.0.0.1")
    {
        aam::annotate::ServerOptions o;
        o.dir = photos;
        o.host = bind;
        o.landmark_template = aam::annotate::resolveTemplate(template_name);
        o.web_dir = aam::annotate::findWebDir({});
        o.port = 0;
        o.max_body_bytes = max_body;
        server = std::make_unique<aam::annotate::AnnotateServer>(std::move(o));
        port = server->bind();
        thread = std::thread([this] { server->run(); });
        for (int i = 0; i < 500 && !server->running(); ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }

    ~AnnotateFixture()
    {
        server->stop();
        thread.join();
    }

    httplib::Client client() const
    {
        httplib::Client c("127.0.0.1", port);
        c.set_url_encode(false);  // send every path exactly as the test writes it
        c.set_read_timeout(10, 0);
        return c;
    }
};

}  // namespace annotate_test
