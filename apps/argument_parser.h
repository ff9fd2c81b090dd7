#ifndef HSLAM_APPS_ARGUMENT_PARSER_H_
#define HSLAM_APPS_ARGUMENT_PARSER_H_

#include <optional>
#include <string>
#include <vector>

#include "core/status.h"

namespace hslam::apps {

// A small declarative command-line parser for one subcommand: declare positionals,
// options (`--name VALUE` or `--name=VALUE`) and flags, then Parse. Unknown options,
// missing values and missing required arguments are usage errors (exit code 2).
class ArgumentParser {
 public:
  ArgumentParser(std::string command, std::string summary);

  void AddPositional(const std::string& name, const std::string& help);
  void AddOption(const std::string& name, const std::string& value_name, const std::string& help,
                 std::optional<std::string> default_value = std::nullopt, bool required = false);
  void AddFlag(const std::string& name, const std::string& help);
  // An option that may be given several times (`--set K=V --set K2=V2`); GetAll returns
  // its values in command-line order. Get returns the last one.
  void AddRepeatedOption(const std::string& name, const std::string& value_name,
                         const std::string& help);

  // Parses argv[first..argc). Sets help_requested() for --help / -h.
  Status Parse(int argc, char** argv, int first);
  bool help_requested() const { return help_requested_; }
  std::string Help() const;

  bool Has(const std::string& name) const;
  std::string Get(const std::string& name) const;                  // value, default or ""
  std::vector<std::string> GetAll(const std::string& name) const;  // every value given
  const std::string& Positional(int i) const { return positional_values_[i]; }
  Status GetDouble(const std::string& name, double* value) const;
  Status GetInt(const std::string& name, int* value) const;

 private:
  struct Option {
    std::string name;
    std::string value_name;  // empty for flags
    std::string help;
    std::optional<std::string> default_value;
    bool required = false;
    std::optional<std::string> value;
    bool repeated = false;
    std::vector<std::string> values;  // every value, in order (repeated options)
  };
  const Option* Find(const std::string& name) const;

  std::string command_;
  std::string summary_;
  std::vector<std::pair<std::string, std::string>> positionals_;
  std::vector<std::string> positional_values_;
  std::vector<Option> options_;
  bool help_requested_ = false;
};

}  // namespace hslam::apps

#endif  // HSLAM_APPS_ARGUMENT_PARSER_H_
