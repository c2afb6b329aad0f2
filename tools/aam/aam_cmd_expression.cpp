// aam expression add MODEL NAME IMAGE POINTS | list MODEL | remove MODEL NAME
// Named expressions: the appearance parameters of an annotated photo, stored in the model under
// a name, so a player script can say "smile 0.8".
#include "commands.h"

#include "dataset.h"
#include "error.h"
#include "expression_apart.h"
#include "model3d.h"
#include "params.h"
#include "projection.h"

#include <algorithm>
#include <iostream>

namespace {

void checkName(const std::string& name)
{
    if (name.empty() || name.size() > 63 ||
        !std::all_of(name.begin(), name.end(), [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-'; }))
        aam::fail("expression name '" + name + "' must be 1-63 letters, digits, '_' or '-'");
}

aam::cli::CommandSetup expressionSetup = [](CLI::App& app) {
    struct Args {
        std::string model, name, image, points;
        bool as_seen = false;
    };
    auto args = std::make_shared<Args>();
    app.require_subcommand(1);
    auto* add = app.add_subcommand("add", "project an annotated photo and store its c under NAME");
    add->add_option("model", args->model, "model file (rewritten in place, atomically)")->required();
    add->add_option("name", args->name, "expression name, e.g. smile")->required();
    add->add_option("image", args->image, "photo showing the expression")->required();
    add->add_option("points", args->points, "its landmarks")->required();
    add->add_flag("--as-seen", args->as_seen,
                  "a model that learnt the expression apart from the pose (aam train/build --3d): keep the photo's head "
                  "turn in c (default: the expression at the model's reference pose, which a script's 'head' turns)");
    auto* list = app.add_subcommand("list", "list the model's named expressions");
    list->add_option("model", args->model, "model file")->required();
    auto* remove = app.add_subcommand("remove", "delete a named expression");
    remove->add_option("model", args->model, "model file")->required();
    remove->add_option("name", args->name, "expression name")->required();
    return [args, add, remove] {
        aam::AamModel model = aam::loadModel(args->model);
        auto& list = model.expressions;
        auto found = std::find_if(list.begin(), list.end(), [&](const auto& e) { return e.name == args->name; });
        if (add->parsed()) {
            checkName(args->name);
            cv::Mat photo;  // decoded once for the landmark check and the projection
            const aam::AnnotatedImage a = aam::readAnnotatedImage(args->image, args->points, &photo, model.channels);
            aam::Projection p = aam::project(model, photo, a.points);
            aam::Vec c = p.c;
            std::string turn_taken;
            if (!args->as_seen && aam::pose3d::hasCByAngles(model))
                if (const auto seen = aam::pose3d::headAngles(model, a.points)) {
                    c = aam::pose3d::expressionOf(model, p.c, *seen);
                    char said[160];
                    std::snprintf(said, sizeof said, ", at the reference pose: the photo's head turn (yaw %.1f, pitch "
                                  "%.1f, roll %.1f degrees) taken out", seen->yaw, seen->pitch, seen->roll);
                    turn_taken = said;
                }
            if (found != list.end())
                found->c = c;
            else
                list.push_back({args->name, c});
            aam::saveModel(args->model, model);
            std::cout << "expression '" << args->name << "' = " << aam::formatParams(c) << " (rebuild PSNR "
                      << p.psnr_db << " dB" << turn_taken << ")\n";
        } else if (remove->parsed()) {
            if (found == list.end())
                aam::failAt(args->model, 0, "has no expression named '" + args->name + "'");
            list.erase(found);
            aam::saveModel(args->model, model);
        } else {
            for (const auto& e : list)
                std::cout << e.name << " " << aam::formatParams(e.c) << "\n";
        }
        return 0;
    };
};

AAM_COMMAND(50, "expression", "named expressions stored in a model (add, list, remove)", expressionSetup);

}  // namespace
