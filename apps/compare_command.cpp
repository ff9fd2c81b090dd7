// hslam compare: runs `hslam map` once per method (child processes of this binary, a few at
// a time), scores every trajectory against relations or a ground truth, and writes one
// table (markdown + JSON) and two plots (apps/compare_runs, apps/compare_outputs).
#include <algorithm>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "apps/commands.h"
#include "apps/compare_outputs.h"
#include "apps/compare_runs.h"
#include "apps/html_report.h"
#include "apps/interrupt.h"
#include "apps/output_transaction.h"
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

// What compare writes into DIR: a compare replaces all of it (runs/ included).
const std::vector<std::string> kCompareOutputs = {"table.md",   "table.json",  "trajectories.png",
                                                  "errors.png", "report.html", "runs"};

constexpr const char* kSummary =
    "Runs `hslam map` on LOG once per method of LIST (comma separated; METHOD or\n"
    "METHOD:MOTION, e.g. odometry,psm,psm:laser), up to --jobs at a time, scores each\n"
    "trajectory with the relation metric (--relations) or ATE/RPE (--groundtruth), and writes\n"
    "DIR/table.md, DIR/table.json, DIR/trajectories.png (all trajectories over the best run's\n"
    "map: hybrid, then frontend, then psm), DIR/errors.png (error over time), DIR/report.html\n"
    "(all of it in one self-contained page) and each run's outputs in DIR/runs/NAME/.\n"
    "--config FILE, every --set KEY=VALUE and a bag's topic and frame options (--scan-topic,\n"
    "...) are passed on to each run's hslam map.";

}  // namespace

int RunCompareCommand(int argc, char** argv) {
  ArgumentParser parser("compare", kSummary);
  parser.AddPositional("LOG", "CARMEN log (plain, .gz or .bz2) or ROS 2 bag (MCAP)");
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
  AddBagOptions(&parser);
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
  // From here on a SIGINT or SIGTERM reaches the runs, which write what they have; the
  // table of what they wrote is marked partial.
  InterruptFlag interrupt;
  // A failing compare leaves DIR as it was: everything goes into a staging folder first.
  std::unique_ptr<OutputTransaction> transaction;
  if (Status s = OutputTransaction::Begin(out, kCompareOutputs, &transaction); !s.ok())
    return ExitCodeFor(s);
  const std::string& staging = transaction->staging_dir();
  std::vector<MethodSpec> specs;
  if (Status s = ParseMethods(parser.Get("--methods"), out, staging, &specs); !s.ok())
    return ExitCodeFor(s);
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
  for (const char* bag_option : kBagOptions)
    if (parser.Has(bag_option))
      settings.insert(settings.end(), {bag_option, parser.Get(bag_option)});

  for (const MethodSpec& spec : specs)
    if (Status s = ProbeMethod(spec, settings); !s.ok()) return ExitCodeFor(s);

  std::vector<RunResult> runs(specs.size());
  for (std::size_t i = 0; i < specs.size(); ++i) runs[i].spec = specs[i];
  RunAll(log, settings, jobs, quiet, &interrupt, &runs);
  const bool partial = interrupt.raised();
  std::string unmatched;
  int scored = 0;
  for (RunResult& run : runs) {
    if (run.error.empty()) ReadRunOutputs(&run);
    if (!run.error.empty()) continue;
    ++scored;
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

  const auto report_failures = [&runs] {
    for (const RunResult& run : runs)
      if (!run.error.empty() && !run.partial)
        std::cerr << kPrefix << "run " << run.spec.name << " failed: " << run.error << "\n";
  };
  // Nothing scored, or scores against the wrong reference: no comparison to replace the
  // earlier one with.
  if (scored == 0 || (!unmatched.empty() && !partial)) {
    report_failures();
    if (scored > 0)
      std::cerr << kPrefix << "the trajectory of " << unmatched << " matches none of "
                << reference_path << " (wrong file for this log?)\n";
    std::cerr << kPrefix << (partial ? "interrupted before any run wrote outputs" : "no comparison")
              << "; nothing written to " << out << "\n";
    return partial ? interrupt.exit_code() : scored == 0 ? 1 : 2;
  }
  const std::string markdown =
      TableMarkdown(log, reference_key, reference_path, settings, runs, map_from, jobs, partial);
  Status status = WriteFileAtomically(staging + "/table.md", markdown);
  if (status.ok())
    status = WriteFileAtomically(
        staging + "/table.json",
        TableJson(log, reference_key, reference_path, settings, runs, map_from, jobs, partial));
  if (status.ok())
    status = WritePlots(staging, log, use_relations ? nullptr : &groundtruth, relations, runs,
                        reference);
  if (status.ok()) {
    HtmlReport html;
    html.title = "hslam compare: " + log;
    html.subtitle = "scored against " + reference_path + (partial ? " (partial: interrupted)" : "");
    html.tables.push_back({"", RowsOfMarkdownTable(markdown)});
    html.images = {{"trajectories over the map of " + map_from, staging + "/trajectories.png"},
                   {"error over time", staging + "/errors.png"}};
    status = WriteHtmlReport(staging + "/report.html", html);
  }
  if (status.ok()) status = transaction->Commit();
  if (!status.ok()) return ExitCodeFor(transaction->AsWrittenToDir(status));
  if (partial) {
    std::cerr << kPrefix << "interrupted; wrote a partial comparison to " << out << "\n";
    return interrupt.exit_code();
  }
  if (!quiet) {
    std::cout << "\n" << markdown.substr(markdown.find("| method")) << "\n";
    std::cout << "wrote " << out
              << "/{table.md, table.json, trajectories.png, errors.png, report.html}\n";
  }
  report_failures();
  return scored < static_cast<int>(runs.size()) ? 1 : 0;
}

}  // namespace hslam::apps
