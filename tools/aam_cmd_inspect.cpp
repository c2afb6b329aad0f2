// aam inspect MODEL [--json]
#include "commands.h"

#include "report.h"

#include <iostream>

namespace {

aam::cli::CommandSetup inspectSetup = [](CLI::App& app) {
    auto path = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    app.add_option("model", *path, "model file")->required();
    app.add_flag("--json", *json, "print a JSON object");
    return [path, json] {
        aam::AamModel model = aam::loadModel(*path);
        if (*json)
            std::cout << aam::modelSummaryJson(model).dump(2) << "\n";
        else
            std::cout << aam::modelSummary(model);
        return 0;
    };
};

AAM_COMMAND(20, "inspect", "summarise a model file", inspectSetup);

}  // namespace
