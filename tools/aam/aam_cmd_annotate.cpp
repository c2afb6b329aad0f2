// `aam annotate DIR`: serves a local web page to mark and correct the landmarks of the photos
// in DIR (docs/annotate.md), proposing them by fitting a model (--model, or one trained as the
// photos are marked). Stops on Ctrl+C or SIGTERM.
#include "commands.h"

#include "annotate_server.h"
#include "error.h"
#include "landmark_template.h"

#include <atomic>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <pthread.h>
#include <thread>

namespace {

using namespace aam::annotate;

struct AnnotateArgs {
    std::string dir;
    std::string template_name;
    std::string model;
    int port = 8321;
    int bootstrap = 5;
    std::string bind = "127.0.0.1";
};

// The template to mark with; with --model its mean shape is the model's.
ServerOptions serverOptions(const AnnotateArgs& args)
{
    ServerOptions o;
    o.dir = args.dir;
    o.host = args.bind;
    o.port = args.port;
    o.bootstrap = args.bootstrap;
    o.model_path = args.model;
    o.web_dir = findWebDir(std::filesystem::read_symlink("/proc/self/exe"));
    if (args.model.empty()) {
        o.landmark_template = resolveTemplate(args.template_name.empty() ? "cootes58" : args.template_name);
    } else {
        o.landmark_template = templateForModel(args.model, args.template_name);
        o.start_shape_source = "model " + std::filesystem::path(args.model).filename().string();
    }
    return o;
}

int runAnnotate(const AnnotateArgs& args)
{
    // Block the stop signals in every thread the server starts; one thread waits for them.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

    AnnotateServer server(serverOptions(args));
    const int port = server.bind();
    const std::string host = args.bind.find(':') != std::string::npos ? "[" + args.bind + "]" : args.bind;
    std::cout << "aam annotate: serving " << args.dir << " at http://" << host << ":" << port
              << "/  (Ctrl+C to stop)" << std::endl;

    std::atomic<bool> signalled{false};
    std::thread waiter([&] {
        int signal = 0;
        sigwait(&stop_signals, &signal);
        signalled = true;
        server.stop();
    });
    const bool served = server.run();
    if (!signalled)
        pthread_kill(waiter.native_handle(), SIGTERM);  // run() ended by itself: wake the waiter
    waiter.join();
    if (!served && !signalled) {
        std::cerr << "aam annotate: the server stopped: cannot accept connections\n";
        return 1;
    }
    std::cout << "aam annotate: stopped" << std::endl;
    return 0;
}

}  // namespace

AAM_COMMAND(80, "annotate", "serve a local web page to mark and correct the landmarks of the photos in DIR",
            [](CLI::App& app) {
                auto args = std::make_shared<AnnotateArgs>();
                app.add_option("DIR", args->dir, "folder of photos; points are saved as .pts beside them")
                    ->required()
                    ->check(CLI::ExistingDirectory);
                app.add_option("--template", args->template_name,
                               "cootes58 (default), ibug68, or a template file (docs/annotate.md)");
                app.add_option("--model", args->model,
                               "propose points by fitting this trained model to each photo as it opens")
                    ->check(CLI::ExistingFile);
                app.add_option("--bootstrap", args->bootstrap,
                               "without --model: train a model once K photos are marked, retrain after each save")
                    ->capture_default_str()
                    ->check(CLI::Range(2, 100000));
                app.add_option("--port", args->port, "port to listen on (0: any free port)")
                    ->capture_default_str()
                    ->check(CLI::Range(0, 65535));
                app.add_option("--bind", args->bind, "address to listen on")->capture_default_str();
                return [args] { return runAnnotate(*args); };
            });
