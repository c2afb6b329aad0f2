#include "annotate_server.h"

#include "error.h"
#include "file_io.h"
#include "guarded_http_server.h"
#include "image_folder.h"
#include "points_json.h"
#include "proposer.h"

#include <httplib.h>

#include <algorithm>
#include <arpa/inet.h>
#include <atomic>
#include <cctype>
#include <cstdlib>
#include <cmath>
#include <map>
#include <mutex>
#include <unistd.h>
#include <nlohmann/json.hpp>

#ifndef AAM_ANNOTATE_SOURCE_WEB_DIR
#define AAM_ANNOTATE_SOURCE_WEB_DIR ""
#endif

namespace aam::annotate {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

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
    // Replacing bytes that are not UTF-8 (e.g. a refused file name quoted in an error) instead
    // of throwing: the answer must still be the JSON it is meant to be.
    res.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace), "application/json");
}

// A loopback address written as one (127.0.0.0/8 in dotted-quad form, ::1), or exactly
// "localhost" (any case). A name that merely starts like one ("127.0.0.1.evil.example") is a
// DNS name anyone can point at 127.0.0.1.
bool isLoopback(const std::string& host)
{
    in_addr v4{};
    in6_addr v6{};
    if (inet_pton(AF_INET, host.c_str(), &v4) == 1)
        return (ntohl(v4.s_addr) >> 24) == 127;
    if (inet_pton(AF_INET6, host.c_str(), &v6) == 1)
        return IN6_IS_ADDR_LOOPBACK(&v6);
    std::string lower = host;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return lower == "localhost";
}

bool isAddressLiteral(const std::string& host)
{
    in_addr v4{};
    in6_addr v6{};
    return inet_pton(AF_INET, host.c_str(), &v4) == 1 || inet_pton(AF_INET6, host.c_str(), &v6) == 1;
}

// This machine's own name ("board", or "board.local" as mDNS names it), any case.
bool isOwnName(const std::string& host)
{
    char name[256] = "";
    if (gethostname(name, sizeof name - 1) != 0 || !*name)
        return false;
    auto lower = [](std::string s) {
        std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
        return s;
    };
    const std::string own = lower(name), asked = lower(host);
    return asked == own || asked == own + ".local";
}

// The host of a Host header ("127.0.0.1:8321" -> "127.0.0.1", "[::1]:80" -> "::1"); "" when
// what follows the host is not ":" and a port number.
std::string hostName(const std::string& header)
{
    std::string host = header, rest;
    if (!header.empty() && header[0] == '[') {
        const auto close = header.find(']');
        if (close == std::string::npos)
            return "";
        host = header.substr(1, close - 1);
        rest = header.substr(close + 1);
    } else if (const auto colon = header.find(':'); colon != std::string::npos) {
        host = header.substr(0, colon);
        rest = header.substr(colon);
    }
    const bool port_ok = rest.empty() || (rest.size() > 1 && rest[0] == ':' &&
                                          std::all_of(rest.begin() + 1, rest.end(), [](unsigned char c) {
                                              return std::isdigit(c);
                                          }));
    return port_ok ? host : "";
}

bool isWrite(const httplib::Request& req) { return req.method != "GET" && req.method != "HEAD"; }

// The media type of a Content-Type header without its parameters, in lower case:
// "Application/JSON ; charset=utf-8" -> "application/json".
std::string mediaType(const std::string& header)
{
    std::string type = header.substr(0, header.find(';'));
    while (!type.empty() && (type.back() == ' ' || type.back() == '\t'))
        type.pop_back();
    type.erase(0, std::min(type.size(), type.find_first_not_of(" \t")));
    std::transform(type.begin(), type.end(), type.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return type;
}

// Whether a request carries a body (declared by length or sent in chunks).
bool hasBody(const httplib::Request& req)
{
    return req.has_header("Transfer-Encoding") || req.get_header_value<std::uint64_t>("Content-Length") > 0;
}

// The routes that take a body; every other request with one is refused before it is read.
bool takesBody(const httplib::Request& req)
{
    return (req.method == "PUT" && (req.path.rfind("/api/points/", 0) == 0 || req.path.rfind("/api/draft/", 0) == 0)) ||
           (req.method == "POST" && req.path.rfind("/api/fit/", 0) == 0);
}

// Answers and closes the connection, so that a body left unread is never taken for a request.
// A tiny icon (an eye over a face outline), so the browser's own /favicon.ico request finds one.
const char kFavicon[] =
    "<svg xmlns='http://www.w3.org/2000/svg' viewBox='0 0 32 32'>"
    "<rect width='32' height='32' rx='6' fill='#272a30'/>"
    "<ellipse cx='16' cy='17' rx='10' ry='12' fill='none' stroke='#4ec9ff' stroke-width='2'/>"
    "<circle cx='12' cy='14' r='2' fill='#ff5a4e'/><circle cx='20' cy='14' r='2' fill='#ff5a4e'/>"
    "<path d='M11 22q5 4 10 0' fill='none' stroke='#4ec9ff' stroke-width='2'/></svg>";


Shape toShape(const EditPoints& points)
{
    Shape s(2 * Eigen::Index(points.size()));
    for (std::size_t k = 0; k < points.size(); ++k) {
        s[2 * Eigen::Index(k)] = points[k] ? points[k]->x : NAN;
        s[2 * Eigen::Index(k) + 1] = points[k] ? points[k]->y : NAN;
    }
    return s;
}

void refuseAndClose(httplib::Response& res, const std::string& message, int status)
{
    res.set_header("Connection", "close");
    sendJson(res, {{"error", message}}, status);
}

}  // namespace

struct AnnotateServer::Impl {
    struct PageFile {
        std::string content, type;
    };

    ServerOptions options;
    ImageFolder folder;
    Proposer proposer;
    // With the ibug68 template and no model file: dlib's generic landmarks propose until the
    // person's own model exists (null otherwise; its predictor is read on the first proposal).
    std::unique_ptr<GenericProposer> generic;
    json template_json;
    std::map<std::string, PageFile> page;
    GuardedHttpServer http{GuardedHttpServer::Limits{}};
    int port = 0;
    std::atomic<bool> stopping{false};
    // A write's version check and the write itself happen under it, so that of two pages
    // writing from the same version one is refused (409), not overwritten.
    std::mutex write_mutex;

    explicit Impl(ServerOptions o)
        : options(std::move(o)),
          folder(options.dir, options.landmark_template.pointCount(), options.landmark_template.mean_shape)
    {
        template_json = templateToJson(options.landmark_template);
        template_json["start_shape_source"] = options.start_shape_source;
        for (const auto& [name, type] : kPageFiles)
            page[name] = {readFileText((options.web_dir / name).string()), type};
        if (!options.model_path.empty())
            proposer.useModelFile(options.model_path);
        else if (options.landmark_template.name == "ibug68")
            generic = std::make_unique<GenericProposer>(options.landmarks_model);
        retrain();
        routes();
    }

    // Train as you go: a model of every done photo, once there are `bootstrap` of them.
    void retrain()
    {
        const auto marked = folder.markedPhotos();
        if (options.model_path.empty() && int(marked.size()) < std::max(options.bootstrap, 2))
            return;
        std::vector<AnnotatedImage> images;
        for (const MarkedPhoto& m : marked) {
            AnnotatedImage image;
            image.name = fs::path(m.name).stem().string();
            image.image_path = m.image.string();
            image.landmark_path = m.landmarks.string();
            images.push_back(std::move(image));
        }
        proposer.train(std::move(images));
    }

    json modelJson() const
    {
        const Proposer::Status st = proposer.status();
        const int marked = int(folder.markedPhotos().size());
        json j = {{"has_model", st.has_model}, {"photos", st.photos}, {"source", st.source},
                  {"training", st.training}, {"trainings", st.trainings}, {"train_ms", st.last_train_ms},
                  {"marked", marked}, {"bootstrap", options.model_path.empty() ? options.bootstrap : 0},
                  {"error", st.error}};
        // Whether an opening proposal comes from the generic landmarks now (no own model yet).
        j["generic"] = bool(generic) && !st.has_model;
        j["generic_source"] = generic ? generic->source() : "";
        return j;
    }

    // The photo to start from for "previous": the nearest one before NAME whose marks are done.
    std::string previousMarked(const std::string& name) const
    {
        std::string found;
        for (const ImageInfo& info : folder.list()) {
            if (info.name >= name)
                break;
            if (info.state == MarkState::Done)
                found = info.name;
        }
        return found;
    }

    json fit(const std::string& name, const FitRequest& r)
    {
        const fs::path photo = folder.imagePath(name);
        const ImageSize size = folder.imageSize(name);
        if (!proposer.current() && generic && (r.start == "open" || r.start == "automatic"))
            return genericFit(name, photo, size);
        if (!proposer.current())
            throw RequestError{409, options.model_path.empty()
                                        ? "no model yet: it is trained once " + std::to_string(options.bootstrap) +
                                              " photos are marked"
                                        : "the model is not loaded"};
        // A start far outside the photo is nothing a page sends, and the fitter's warp would
        // only read borders: within the photo and its own size around it.
        const cv::Rect2d reach(-size.width, -size.height, 3.0 * size.width, 3.0 * size.height);
        auto within = [&](double x, double y) { return x >= reach.x && y >= reach.y && x <= reach.br().x && y <= reach.br().y; };
        for (const auto& p : r.points)
            if (p && !within(p->x, p->y))
                throw RequestError{400, "a start point lies far outside the photo"};
        if (r.start == "box" && !(within(r.box.x, r.box.y) && within(r.box.br().x, r.box.br().y)))
            throw RequestError{400, "the box lies far outside the photo"};
        ProposalStart start;
        std::string from = r.start;
        std::string previous = r.start == "open" || r.start == "previous" ? previousMarked(name) : "";
        if (r.start == "previous" && previous.empty())
            throw RequestError{409, "no photo before " + name + " is marked"};
        if (r.start == "box") {
            start.kind = ProposalStart::Kind::Box;
            start.box = r.box;
        } else if (r.start == "points") {
            start.kind = ProposalStart::Kind::Points;
            start.points = toShape(r.points);
            start.fixed = r.fixed;
        } else if (!previous.empty()) {
            start.kind = ProposalStart::Kind::Points;
            start.points = toShape(folder.loadSaved(previous).points);
            start.or_automatic = r.start == "open";  // "previous" asks for that start alone
            from = "previous " + previous;
        } else {
            from = "automatic";
        }
        Proposal p = proposer.propose(photo.string(), start);
        if (p.automatic)
            from = "automatic (fitted better than from previous " + previous + ")";
        json points = json::array();
        for (int k = 0; k < pointCount(p.points); ++k)
            points.push_back({std::clamp(p.points[2 * k], 0.0, double(size.width)),
                              std::clamp(p.points[2 * k + 1], 0.0, double(size.height))});
        return {{"name", name}, {"points", points}, {"residual", p.residual}, {"converged", p.converged},
                {"confidence", p.good ? "good" : "uncertain"}, {"iterations", p.iterations},
                {"milliseconds", p.milliseconds}, {"start", from}, {"regressed", p.regressed},
                {"generic", false}, {"model_source", p.model_source},
                {"model", {{"photos", p.model_photos}, {"source", p.model_source}}}};
    }

    // The opening proposal before the person's own model exists: the generic landmarks' points
    // of the surest face; 409 when they find none (the page then asks for clicks, as without).
    json genericFit(const std::string& name, const fs::path& photo, const ImageSize& size)
    {
        const std::optional<Proposal> p = generic->propose(photo.string());
        if (!p)
            throw RequestError{409, "no face found by " + generic->source() + " in " + name};
        json points = json::array();
        for (int k = 0; k < pointCount(p->points); ++k)
            points.push_back({std::clamp(p->points[2 * k], 0.0, double(size.width)),
                              std::clamp(p->points[2 * k + 1], 0.0, double(size.height))});
        return {{"name", name}, {"points", points}, {"residual", 0.0}, {"converged", false},
                {"confidence", "uncertain"}, {"iterations", 0}, {"milliseconds", p->milliseconds},
                {"start", "generic"}, {"regressed", false}, {"generic", true}, {"model_source", p->model_source},
                {"model", {{"photos", 0}, {"source", p->model_source}}}};
    }

    // False, having answered 409 with the current version, when a write was made from a
    // version of NAME's points other than the current one (empty: a program that sends none).
    bool versionIsCurrent(const std::string& name, const std::string& version, httplib::Response& res) const
    {
        const std::string current = folder.version(name);
        if (version.empty() || version == current)
            return true;
        sendJson(res, {{"error", name + " was changed since this page read it (by another tab or program): "
                                        "reload it; nothing was written"},
                       {"version", current}},
                 409);
        return false;
    }

    std::string stateOf(const std::string& name) const
    {
        for (const ImageInfo& info : folder.list())
            if (info.name == name)
                return markStateName(info.state);
        return "none";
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

    // A page on another site must not reach the photos through a DNS name of its own that it
    // points at this server (DNS rebinding). On loopback: a loopback address or "localhost";
    // bound elsewhere (--bind): any address literal, "localhost" or this machine's own name.
    // Never an empty or missing Host.
    bool hostAllowed(const std::string& host_header) const
    {
        const std::string host = hostName(host_header);
        if (host.empty())
            return false;
        if (isLoopback(options.host))
            return isLoopback(host);
        return isAddressLiteral(host) || isLoopback(host) || isOwnName(host);
    }

    // Checks made on the request line and headers, before any body is read.
    bool acceptable(const httplib::Request& req, httplib::Response& res)
    {
        if (stopping) {
            refuseAndClose(res, "the annotator is stopping", 503);
            return false;
        }
        const std::string host_header = req.get_header_value("Host");
        if (!hostAllowed(host_header)) {
            refuseAndClose(res, "unexpected Host header", 403);
            return false;
        }
        // A browser names the page that sends a write; only the annotator's own page may.
        if (isWrite(req) && req.has_header("Origin") && req.get_header_value("Origin") != "http://" + host_header) {
            refuseAndClose(res, "writes are only accepted from the annotator's own page", 403);
            return false;
        }
        if (hasBody(req) && !takesBody(req)) {
            refuseAndClose(res, "this request takes no body", 405);
            return false;
        }
        // Writes need a JSON content type, which a cross-site form cannot send without CORS;
        // exactly that type ("application/jsonx" is another one), parameters allowed.
        if (isWrite(req) && mediaType(req.get_header_value("Content-Type")) != "application/json") {
            refuseAndClose(res, "the body must be sent as application/json", 415);
            return false;
        }
        if (req.get_header_value<std::uint64_t>("Content-Length") > options.max_body_bytes) {
            refuseAndClose(res, "request body too large", 413);
            return false;
        }
        return true;
    }

    // Reads the body, at most max_body_bytes of it whatever was declared (a chunked body
    // declares no length): false, having answered, when it is larger or breaks off.
    bool readBody(const httplib::ContentReader& reader, std::string& body, httplib::Response& res)
    {
        bool too_large = false;
        const bool complete = reader([&](const char* data, std::size_t size) {
            too_large = size > options.max_body_bytes - body.size();
            if (!too_large)
                body.append(data, size);
            return !too_large;
        });
        if (too_large)
            refuseAndClose(res, "request body too large", 413);
        else if (!complete)
            refuseAndClose(res, "the request body is incomplete", 400);
        return complete && !too_large;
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
        // One request a connection, read within 2 s of its accept, and a connection that sends
        // nothing for 1 s closed (guarded_http_server.h): an idle kept-alive connection would
        // otherwise hold stop() for the keep-alive timeout, and a slow one every thread.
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
                               {"note", loaded.note}, {"has_saved", loaded.has_saved},
                               {"shape_distance", loaded.shape_distance}, {"implausible", loaded.implausible},
                               {"version", folder.version(name)}});
            });
        });
        // Bodies are read by the handlers themselves, through readBody's limit.
        http.Put(R"(/api/points/(.*))", [this](const httplib::Request& req, httplib::Response& res,
                                              const httplib::ContentReader& reader) {
            guarded(res, [&] {
                const std::string name = req.matches[1];
                folder.imagePath(name);  // refuse a bad name before looking at the body
                std::string body;
                if (!readBody(reader, body, res))
                    return;
                const EditPoints points = parsePointsBody(body, false);
                std::string version;
                {
                    std::lock_guard lock(write_mutex);
                    if (!versionIsCurrent(name, parseBodyVersion(body), res))
                        return;
                    folder.save(name, points);
                    version = folder.version(name);
                }
                retrain();
                sendJson(res, {{"name", name}, {"state", stateOf(name)}, {"version", version}});
            });
        });
        http.Put(R"(/api/draft/(.*))", [this](const httplib::Request& req, httplib::Response& res,
                                             const httplib::ContentReader& reader) {
            guarded(res, [&] {
                const std::string name = req.matches[1];
                folder.imagePath(name);
                std::string body;
                if (!readBody(reader, body, res))
                    return;
                const EditPoints points = parsePointsBody(body, true);
                std::lock_guard lock(write_mutex);
                if (!versionIsCurrent(name, parseBodyVersion(body), res))
                    return;
                const MarkState state = folder.saveDraft(name, points);
                sendJson(res, {{"name", name}, {"state", markStateName(state)}, {"version", folder.version(name)}});
            });
        });
        // Revert to saved: the draft goes, the saved points come back.
        http.Delete(R"(/api/draft/(.*))", [this](const httplib::Request& req, httplib::Response& res) {
            guarded(res, [&] {
                const std::string name = req.matches[1];
                folder.imagePath(name);
                std::lock_guard lock(write_mutex);
                if (!versionIsCurrent(name, req.get_param_value("version"), res))
                    return;
                const MarkState state = folder.removeDraft(name);
                const LoadedPoints saved = folder.loadSaved(name);
                sendJson(res, {{"name", name}, {"state", markStateName(state)}, {"points", pointsJson(saved.points)},
                               {"source", saved.source}, {"note", saved.note}, {"version", folder.version(name)}});
            });
        });
        http.Get("/api/model", [this](const httplib::Request&, httplib::Response& res) {
            guarded(res, [&] { sendJson(res, modelJson()); });
        });
        http.Post(R"(/api/fit/(.*))", [this](const httplib::Request& req, httplib::Response& res,
                                            const httplib::ContentReader& reader) {
            guarded(res, [&] {
                const std::string name = req.matches[1];
                folder.imagePath(name);
                std::string body;
                if (!readBody(reader, body, res))
                    return;
                const FitRequest r = parseFitRequest(body, options.landmark_template.pointCount());
                sendJson(res, fit(name, r));
            });
        });
        http.Get("/favicon.ico", [](const httplib::Request&, httplib::Response& res) {
            res.set_header("Cache-Control", "max-age=86400");
            res.set_content(kFavicon, "image/svg+xml");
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

void AnnotateServer::stop()
{
    impl_->stopping = true;
    impl_->http.cutReaders();
    impl_->http.stop();
}

bool AnnotateServer::running() const { return impl_->http.is_running(); }

void AnnotateServer::waitForTraining() const { impl_->proposer.waitIdle(); }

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
