#include <iostream>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "pshield/models/error.hpp"
#include "pshield/models/validate.hpp"

namespace pshield::cli {

void register_validate(CLI::App& app, Common& common, Action& action) {
  struct Options {
    std::vector<std::string> files;
    bool json = false;
  };
  auto opts = std::make_shared<Options>();
  auto* sub =
      app.add_subcommand("validate", "Check scenario (.json), map (.map) and .scen files; exit 2 on the first bad one");
  sub->add_option("files", opts->files, "Files to check")->required();
  sub->add_flag("--json", opts->json, "Print one JSON object with a result per file");
  add_common_options(*sub, common);
  sub->callback([opts, &common, &action] {
    action = [opts, &common]() -> int {
      const MapSearchPath search = common.search_path();
      nlohmann::ordered_json report = {{"files", nlohmann::ordered_json::array()}};
      int rc = kExitOk;
      for (const auto& f : opts->files) {
        nlohmann::ordered_json entry = {{"file", f}};
        try {
          const FileSummary summary = validate_file(f, search);
          entry["valid"] = true;
          entry["kind"] = summary.kind;
          entry["summary"] = summary.text;
          if (!opts->json && !common.quiet) std::cout << "ok " << escape_control(f) << ": " << summary.text << '\n';
        } catch (const Error& e) {
          rc = kExitBadInput;
          entry["valid"] = false;
          entry["error"] = {{"id", e.id()},           {"message", e.message()},
                            {"file", e.where().file}, {"pointer", e.where().pointer},
                            {"line", e.where().line}, {"column", e.where().column},
                            {"text", e.what()}};
          std::cerr << e.what() << '\n';
        }
        report["files"].push_back(std::move(entry));
      }
      if (opts->json) std::cout << report.dump(2) << '\n';
      return rc;
    };
  });
}

}  // namespace pshield::cli
