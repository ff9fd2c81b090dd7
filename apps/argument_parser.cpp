#include "apps/argument_parser.h"

#include <charconv>
#include <cmath>
#include <sstream>
#include <string_view>

namespace hslam::apps {

ArgumentParser::ArgumentParser(std::string command, std::string summary)
    : command_(std::move(command)), summary_(std::move(summary)) {}

void ArgumentParser::AddPositional(const std::string& name, const std::string& help) {
  positionals_.emplace_back(name, help);
}

void ArgumentParser::AddOption(const std::string& name, const std::string& value_name,
                               const std::string& help, std::optional<std::string> default_value,
                               bool required) {
  options_.push_back(
      {name, value_name, help, std::move(default_value), required, std::nullopt, false, {}});
}

void ArgumentParser::AddFlag(const std::string& name, const std::string& help) {
  options_.push_back({name, "", help, std::nullopt, false, std::nullopt, false, {}});
}

void ArgumentParser::AddRepeatedOption(const std::string& name, const std::string& value_name,
                                       const std::string& help) {
  options_.push_back({name, value_name, help, std::nullopt, false, std::nullopt, true, {}});
}

const ArgumentParser::Option* ArgumentParser::Find(const std::string& name) const {
  for (const Option& option : options_)
    if (option.name == name) return &option;
  return nullptr;
}

Status ArgumentParser::Parse(int argc, char** argv, int first) {
  const std::string prefix = "hslam " + command_ + ": ";
  bool options_ended = false;
  for (int i = first; i < argc; ++i) {
    std::string arg = argv[i];
    if (options_ended) {
      if (positional_values_.size() >= positionals_.size())
        return Status::InvalidInput(prefix + "unexpected argument '" + arg + "' (see --help)");
      positional_values_.push_back(arg);
      continue;
    }
    if (arg == "--") {  // what follows is positional, even if it starts with "--"
      options_ended = true;
      continue;
    }
    if (arg == "--help" || arg == "-h") {
      help_requested_ = true;
      return Status::Ok();
    }
    if (arg.size() > 2 && arg.compare(0, 2, "--") == 0) {
      std::optional<std::string> inline_value;
      const size_t equals = arg.find('=');
      if (equals != std::string::npos) {
        inline_value = arg.substr(equals + 1);
        arg = arg.substr(0, equals);
      }
      Option* option = const_cast<Option*>(Find(arg));
      if (option == nullptr)
        return Status::InvalidInput(prefix + "unknown option '" + arg + "' (see --help)");
      if (option->value && !option->repeated)
        return Status::InvalidInput(prefix + arg + " given twice");
      if (option->value_name.empty()) {
        if (inline_value) return Status::InvalidInput(prefix + arg + " takes no value");
        option->value = "true";
        continue;
      }
      // "--out --quiet" forgot the folder: a value that looks like an option must be
      // given inline ("--out=--odd-name").
      const bool next_is_value = i + 1 < argc && std::string_view(argv[i + 1]).substr(0, 2) != "--";
      if (inline_value) {
        option->value = *inline_value;
      } else if (next_is_value) {
        option->value = argv[++i];
      } else {
        return Status::InvalidInput(prefix + arg + " needs a value (" + option->value_name + ")");
      }
      option->values.push_back(*option->value);
      continue;
    }
    if (positional_values_.size() >= positionals_.size())
      return Status::InvalidInput(prefix + "unexpected argument '" + arg + "' (see --help)");
    positional_values_.push_back(arg);
  }
  if (positional_values_.size() < positionals_.size())
    return Status::InvalidInput(prefix + "missing " +
                                positionals_[positional_values_.size()].first + " (see --help)");
  for (const Option& option : options_)
    if (option.required && !option.value)
      return Status::InvalidInput(prefix + "missing " + option.name + " " + option.value_name);
  return Status::Ok();
}

std::string ArgumentParser::Help() const {
  std::ostringstream out;
  out << "usage: hslam " << command_;
  for (const auto& [name, help] : positionals_) out << " " << name;
  for (const Option& option : options_) {
    out << (option.required ? " " : " [") << option.name;
    if (!option.value_name.empty()) out << " " << option.value_name;
    if (option.repeated) out << " ...";
    if (!option.required) out << "]";
  }
  out << "\n\n" << summary_ << "\n";
  if (!positionals_.empty()) out << "\narguments:\n";
  for (const auto& [name, help] : positionals_) {
    out << "  " << name << std::string(name.size() < 22 ? 24 - name.size() : 2, ' ') << help
        << "\n";
  }
  out << "\noptions:\n";
  for (const Option& option : options_) {
    std::string left = option.name + (option.value_name.empty() ? "" : " " + option.value_name);
    out << "  " << left << std::string(left.size() < 22 ? 24 - left.size() : 2, ' ') << option.help;
    if (option.default_value) out << " (default: " << *option.default_value << ")";
    out << "\n";
  }
  out << "  --help                  show this help\n";
  return out.str();
}

bool ArgumentParser::Has(const std::string& name) const {
  const Option* option = Find(name);
  return option != nullptr && option->value.has_value();
}

std::string ArgumentParser::Get(const std::string& name) const {
  const Option* option = Find(name);
  if (option == nullptr) return "";
  if (option->value) return *option->value;
  return option->default_value.value_or("");
}

std::vector<std::string> ArgumentParser::GetAll(const std::string& name) const {
  const Option* option = Find(name);
  return option == nullptr ? std::vector<std::string>{} : option->values;
}

Status ArgumentParser::GetDouble(const std::string& name, double* value) const {
  const std::string text = Get(name);
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *value);
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(*value))
    return Status::InvalidInput("hslam " + command_ + ": " + name + " expects a number, got '" +
                                text + "'");
  return Status::Ok();
}

Status ArgumentParser::GetInt(const std::string& name, int* value) const {
  const std::string text = Get(name);
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *value);
  if (text.empty() || ec != std::errc() || ptr != end)
    return Status::InvalidInput("hslam " + command_ + ": " + name + " expects an integer, got '" +
                                text + "'");
  return Status::Ok();
}

}  // namespace hslam::apps
