#include "annotate_server.h"

#include "error.h"
#include "file_io.h"
#include "image_folder.h"
#include "points_json.h"

#include <httplib.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>

#ifndef AAM_ANNOTATE_SOURCE_WEB_DIR
#define AAM_ANNOTATE_SOURCE_WEB_DIR ""
#endif

namespace aam::annotate {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct PageFile {
    std::string content, type;
};

// The page's own files, read once at start: nothing else under web_dir is ever served.
const std::pair<const char*, const char*> kPageFiles[] = {
    {"index.html", "text/html; charset=utf-8"},
    {"annotate.css", "text/css; charset=utf-8"},
    {"annotate.js", "text/javascript; charset=utf-8"},
};

json pointsJson(const EditPoints& points)
{
    json list = json::array();
    for (const auto& p : points)
        list.push_back(p ? json::array({p->x, p->y}) : json(nullptr));
    return list;
}

void sendJson(httplib::Response& res, const json& body, int status = 200)
{
    res.status = status;
    res.set_header("Cache-Control", "no-store");
    res.set_content(body.dump(), "application/json");
}

bool isLoopback(const std::string& host)
{
    return host == "127.0.0.1" || host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

// The host name of a Host header ("127.0.0.1:8321" -> "127.0.0.1", "[::1]:80" -> "::1").
std::string hostName(const std::string& header)
{
    if (!header.empty() && header[0] == '[') {
        auto close = header.find(']');
        return close == std::string::npos ? header : header.substr(1, close - 1);
    }
    return header.substr(0, header.find(':'));
}

}  // namespace

struct AnnotateServer::Impl {
    ServerOptions options;
    ImageFolder folder;
    json template_json;
    std::map<std::string, PageFile> page;
    httplib::Server http;
    int port = 0;

    explicit Impl(ServerOptions o)
        : options(std::move(o)), folder(options.dir, options.landmark_template.pointCount())
    {
        template_json = templateToJson(options.landmark_template);
        template_json["start_shape_source"] = options.start_shape_source;
        for (const auto& [name, type] : kPageFiles)
            page[name] = {readFileText((options.web_dir / name).string()), type};
        routes();
    }

    // Runs a handler, turning refusals into JSON errors with their status.
    template <class F>
    void guarded(httplib::Response& res, F&& handler)
    {
        try {
            handler();
        } catch (const RequestError& e) {
            sendJson(res, {{"error", e.message}}, e.status);
        } catch (const std::exception& e) {
            sendJson(res, {{"error", e.what()}}, 500);
        }
    }

    bool acceptable(const httplib::Request& req, httplib::Response& res)
    {
        // A page on another site must not reach the photos through a name that resolves to
        // 127.0.0.1 (DNS rebinding): on loopback, only loopback host names are answered.
        if (isLoopback(options.host) && !isLoopback(hostName(req.get_header_value("Host")))) {
            sendJson(res, {{"error", "unexpected Host header"}}, 403);
            return false;
        }
        // Writes need a JSON content type, which a cross-site form cannot send without CORS.
        if ((req.method == "PUT" || req.method == "POST") &&
            req.get_header_value("Content-Type").rfind("application/json", 0) != 0) {
            sendJson(res, {{"error", "the body must be sent as application/json"}}, 415);
            return false;
        }
        if (req.body.size() > options.max_body_bytes) {
            sendJson(res, {{"error", "request body too large"}}, 413);
            return false;
        }
        return true;
    }

    void routes()
    {
        // SO_REUSEADDR only: cpp-httplib's default also sets SO_REUSEPORT, which would let a
        // second annotator share the port and answer half the requests from another folder.
        http.set_socket_options([](socket_t sock) {
            int yes = 1;
            setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
        });
        http.set_payload_max_length(options.max_body_bytes);
        http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
            return acceptable(req, res) ? httplib::Server::HandlerResponse::Unhandled
                                        : httplib::Server::HandlerResponse::Handled;
        });
        http.Get("/", [this](const httplib::Request&, httplib::Response& res) { servePage("index.html", res); });
        http.Get(R"(/([a-z]+\.(html|css|js)))", [this](const httplib::Request& req, httplib::Response& res) {
            servePage(req.matches[1], res);
        });
        http.Get("/api/template", [this](const httplib::Request&, httplib::Response& res) {
            sendJson(res, template_json);
        });
        http.Get("/api/images", [this](const httplib::Request&, httplib::Response& res) {
            guarded(res, [&] {
                json list = json::array();
                for (const auto& info : folder.list())
                    list.push_back({{"name", info.name}, {"state", markStateName(info.state)}, {"source", info.source}});
                sendJson(res, list);
            });
        });
        http.Get(R"(/api/images/(.*))", [this](const httplib::Request& req, httplib::Response& res) {
            guarded(res, [&] {
                const std::string name = req.matches[1];
                auto image = folder.browserImage(name);
                res.set_header("Cache-Control", "no-store");
                res.set_content(std::move(image.bytes), image.content_type);
            });
        });
        http.Get(R"(/api/points/(.*))", [this](const httplib::Request& req, httplib::Response& res) {
            guarded(res, [&] {
                const std::string name = req.matches[1];
                const ImageSize size = folder.imageSize(name);
                LoadedPoints loaded = folder.load(name);
                sendJson(res, {{"name", name}, {"width", size.width}, {"height", size.height},
                               {"points", pointsJson(loaded.points)}, {"source", loaded.source},
                               {"note", loaded.note}});
            });
        });
        http.Put(R"(/api/points/(.*))", [this](const httplib::Request& req, httplib::Response& res) {
            guarded(res, [&] {
                const std::string name = req.matches[1];
                folder.imagePath(name);  // refuse a bad name before looking at the body
                folder.save(name, parsePointsBody(req.body, false));
                sendJson(res, {{"name", name}, {"state", "done"}});
            });
        });
        http.Put(R"(/api/draft/(.*))", [this](const httplib::Request& req, httplib::Response& res) {
            guarded(res, [&] {
                const std::string name = req.matches[1];
                folder.imagePath(name);
                folder.saveDraft(name, parsePointsBody(req.body, true));
                sendJson(res, {{"name", name}, {"state", "partial"}});
            });
        });
    }

    void servePage(const std::string& name, httplib::Response& res)
    {
        auto it = page.find(name);
        if (it == page.end()) {
            sendJson(res, {{"error", "no such page file"}}, 404);
            return;
        }
        res.set_header("Cache-Control", "no-store");
        res.set_content(it->second.content, it->second.type);
    }
};

AnnotateServer::AnnotateServer(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}

AnnotateServer::~AnnotateServer() { stop(); }

int AnnotateServer::bind()
{
    const auto& o = impl_->options;
    if (o.port == 0) {
        impl_->port = impl_->http.bind_to_any_port(o.host);
    } else if (impl_->http.bind_to_port(o.host, o.port)) {
        impl_->port = o.port;
    } else {
        impl_->port = -1;
    }
    if (impl_->port <= 0)
        fail("cannot listen on " + o.host + ":" + std::to_string(o.port) + " (address in use or not valid here)");
    return impl_->port;
}

bool AnnotateServer::run() { return impl_->http.listen_after_bind(); }

void AnnotateServer::stop() { impl_->http.stop(); }

bool AnnotateServer::running() const { return impl_->http.is_running(); }

fs::path findWebDir(const fs::path& exe)
{
    std::vector<fs::path> candidates;
    if (const char* env = std::getenv("AAM_ANNOTATE_WEB"))
        candidates.emplace_back(env);
    if (!exe.empty())
        candidates.push_back(exe.parent_path() / ".." / "share" / "aam" / "annotate");
    if (*AAM_ANNOTATE_SOURCE_WEB_DIR)
        candidates.emplace_back(AAM_ANNOTATE_SOURCE_WEB_DIR);
    for (const auto& dir : candidates) {
        std::error_code ec;
        if (fs::is_regular_file(dir / "index.html", ec))
            return dir;
    }
    std::string tried;
    for (const auto& dir : candidates) {
        // (appended in two steps: GCC 12 warns falsely on " " + std::string here, PR 105329)
        tried += ' ';
        tried += dir.string();
    }
    fail("cannot find the annotator's page files (index.html); looked in:" + tried +
         " (set AAM_ANNOTATE_WEB to the folder)");
}

}  // namespace aam::annotate
