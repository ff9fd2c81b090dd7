// hslam compare: runs `hslam map` once per method (child processes of this binary, a few at
// a time), scores every trajectory against relations or a ground truth, and writes one
// table (markdown + JSON) and two plots (apps/compare_runs, apps/compare_outputs).
#include <algorithm>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "apps/commands.h"
#include "apps/compare_outputs.h"
#include "apps/compare_runs.h"
#include "apps/html_report.h"
#include "core/file_io.h"
#include "core/trajectory_io.h"
#include "evaluation/relations.h"
#include "evaluation/trajectory_metrics.h"

namespace hslam::apps {
namespace {

using compare::BetterReference;
using compare::kPrefix;
using compare::MethodSpec;
using compare::ParseMethods;
using compare::ProbeMethod;
using compare::ReadRunOutputs;
using compare::RunAll;
using compare::RunResult;
using compare::TableJson;
using compare::TableMarkdown;
using compare::WritePlots;

constexpr const char* kSummary =
    "Runs `hslam map` on LOG once per method of LIST (comma separated; METHOD or\n"
    "METHOD:MOTION, e.g. odometry,psm,psm:laser), up to --jobs at a time, scores each\n"
    "trajectory with the relation metric (--relations) or ATE/RPE (--groundtruth), and writes\n"
    "DIR/table.md, DIR/table.json, DIR/trajectories.png (all trajectories over the best run's\n"
    "map: hybrid, then frontend, then psm), DIR/errors.png (error over time), DIR/report.html\n"
    "(all of it in one self-contained page) and each run's outputs in DIR/runs/NAME/.\n"
    "--config FILE and every --set KEY=VALUE are passed on to each run's hslam map.";

}  // namespace

int RunCompareCommand(int argc, char** argv) {
  ArgumentParser parser("compare", kSummary);
  parser.AddPositional("LOG", "CARMEN log (plain, .gz or .bz2)");
  parser.AddOption("--relations", "R", "relations file (t1 t2 x y z roll pitch yaw per line)");
  parser.AddOption("--groundtruth", "G.tum", "ground-truth trajectory (TUM format)");
  parser.AddOption("--methods", "LIST", "comma-separated METHOD or METHOD:MOTION entries",
                   std::nullopt, /*required=*/true);
  parser.AddOption("--out", "DIR", "output folder (created if missing)", std::nullopt, true);
  parser.AddOption("--jobs", "N", "runs at a time (default: cores, at most one per method)");
  parser.AddOption("--config", "FILE", "configuration file passed to every run's hslam map");
  parser.AddRepeatedOption("--set", "KEY=VALUE",
                           "configuration override passed to every run's hslam map (repeatable)");
  parser.AddFlag("--quiet", "print nothing but errors");
  if (const int code = ParseOrExit(parser, argc, argv); code >= 0) return code;

  if (parser.Has("--relations") == parser.Has("--groundtruth"))
    return ExitCodeFor(Status::InvalidInput(std::string(kPrefix) +
                                            "give exactly one of --relations or --groundtruth"));
  const std::string log = parser.Positional(0);
  const std::string out = parser.Get("--out");
  const bool quiet = parser.Has("--quiet");
  if (Status s = CheckReadableFile(log); !s.ok()) return ExitCodeFor(s);
  std::vector<evaluation::Relation> relations;
  Trajectory groundtruth;
  const bool use_relations = parser.Has("--relations");
  const std::string reference_path = parser.Get(use_relations ? "--relations" : "--groundtruth");
  if (Status s = use_relations ? evaluation::ReadRelations(reference_path, &relations)
                               : ReadTumTrajectory(reference_path, &groundtruth);
      !s.ok())
    return ExitCodeFor(s);
  if (!use_relations && groundtruth.size() < 2)
    return ExitCodeFor(Status::InvalidInput(reference_path + ": fewer than 2 poses"));
  std::vector<MethodSpec> specs;
  if (Status s = ParseMethods(parser.Get("--methods"), out, &specs); !s.ok()) return ExitCodeFor(s);
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (parser.Has("--jobs")) {
    if (Status s = parser.GetInt("--jobs", &jobs); !s.ok()) return ExitCodeFor(s);
    if (jobs < 1) return ExitCodeFor(Status::InvalidInput(std::string(kPrefix) + "--jobs < 1"));
  }
  jobs = std::min(jobs, static_cast<int>(specs.size()));
  std::vector<std::string> settings;
  if (parser.Has("--config")) settings = {"--config", parser.Get("--config")};
  for (const std::string& assignment : parser.GetAll("--set"))
    settings.insert(settings.end(), {"--set", assignment});

  for (const MethodSpec& spec : specs)
    if (Status s = ProbeMethod(spec, settings); !s.ok()) return ExitCodeFor(s);

  std::vector<RunResult> runs(specs.size());
  for (std::size_t i = 0; i < specs.size(); ++i) runs[i].spec = specs[i];
  RunAll(log, settings, jobs, quiet, &runs);
  std::string unmatched;
  for (RunResult& run : runs) {
    if (run.error.empty()) ReadRunOutputs(&run);
    if (!run.error.empty()) continue;
    if (use_relations) {
      run.relations = evaluation::EvaluateRelations(run.trajectory, relations);
      run.primary_error = run.relations.all.translation_m.mean;
      if (run.relations.all.count == 0) unmatched = run.spec.name;
    } else {
      run.ate = evaluation::ComputeAte(run.trajectory, groundtruth);
      run.rpe = evaluation::ComputeRpe(run.trajectory, groundtruth);
      run.primary_error = run.ate.position_error_m.rmse;
      if (run.ate.estimated_poses - run.ate.unmatched < 2) unmatched = run.spec.name;
    }
  }
  const RunResult* reference = nullptr;
  for (const RunResult& run : runs)
    if (run.error.empty() && (reference == nullptr || BetterReference(run, *reference)))
      reference = &run;
  const std::string map_from = reference != nullptr ? reference->spec.name : "";
  const std::string reference_key = use_relations ? "relations" : "groundtruth";

  const std::string markdown =
      TableMarkdown(log, reference_key, reference_path, settings, runs, map_from, jobs);
  Status status = EnsureDirectory(out);
  if (status.ok()) status = WriteFileAtomically(out + "/table.md", markdown);
  if (status.ok())
    status = WriteFileAtomically(out + "/table.json", TableJson(log, reference_key, reference_path,
                                                                settings, runs, map_from, jobs));
  if (status.ok())
    status =
        WritePlots(out, log, use_relations ? nullptr : &groundtruth, relations, runs, reference);
  if (status.ok()) {
    HtmlReport html;
    html.title = "hslam compare: " + log;
    html.subtitle = "scored against " + reference_path;
    html.tables.push_back({"", RowsOfMarkdownTable(markdown)});
    html.images = {{"trajectories over the map of " + map_from, out + "/trajectories.png"},
                   {"error over time", out + "/errors.png"}};
    status = WriteHtmlReport(out + "/report.html", html);
  }
  if (!status.ok()) return ExitCodeFor(status);
  if (!quiet) {
    std::cout << "\n" << markdown.substr(markdown.find("| method")) << "\n";
    std::cout << "wrote " << out
              << "/{table.md, table.json, trajectories.png, errors.png, report.html}\n";
  }
  int exit_code = 0;
  for (const RunResult& run : runs) {
    if (run.error.empty()) continue;
    std::cerr << kPrefix << "run " << run.spec.name << " failed: " << run.error << "\n";
    exit_code = 1;
  }
  if (exit_code == 0 && !unmatched.empty()) {
    std::cerr << kPrefix << "the trajectory of " << unmatched << " matches none of "
              << reference_path << " (wrong file for this log?)\n";
    return 2;
  }
  return exit_code;
}

}  // namespace hslam::apps
