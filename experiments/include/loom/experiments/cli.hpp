#pragma once
// The `loom` command line: a table of subcommands, each a function from arguments to an exit
// code. Commands write to the streams they are given; nothing else in Loom prints.
#include <functional>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace loom::experiments {

// Parsed arguments: positionals and --flags (with or without a value), checked against what the
// command declares so a misspelt flag is an error, not silently ignored.
class Args {
 public:
  // `flags` maps each known flag (without dashes) to whether it takes a value.
  Args(const std::vector<std::string>& argv, const std::map<std::string, bool>& flags);
  const std::vector<std::string>& positional() const { return positional_; }
  bool has(const std::string& flag) const { return values_.count(flag) > 0; }
  std::string get(const std::string& flag, const std::string& fallback = "") const;
  double get_double(const std::string& flag, double fallback) const;
  long get_int(const std::string& flag, long fallback) const;

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
};

struct Command {
  std::string name;
  std::string usage;
  std::string summary;
  std::function<int(const std::vector<std::string>&, std::ostream&, std::ostream&)> run;
  std::string options;  // one "  --flag VALUE  what it does" line per option, for `loom help COMMAND`
};

const std::vector<Command>& commands();
// `loom help COMMAND`, `loom COMMAND --help`: the command's usage, summary and options.
void print_command_help(const Command& c, std::ostream& out);
int run_cli(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err);

// Subcommands (one file each under src/cli/).
int cmd_check(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int cmd_params(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int cmd_validate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int cmd_sheet(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int cmd_run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int cmd_primitive(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int cmd_study(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int cmd_compare(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int cmd_remesh(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int cmd_quality(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int cmd_fuzz(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int cmd_render(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int cmd_ccd(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int cmd_convert(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int cmd_export(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// Scene-format flags shared by run, validate and convert (src/cli/convert.cpp):
// --format arcsim|loom|auto, --ignore-unsupported, --frames (an endless ARCSim scene's length).
struct ArcsimImportOptions;
struct ArcsimImport;
enum class SceneFormat;
ArcsimImportOptions arcsim_options(const Args& args);
SceneFormat scene_format(const Args& args);
// The one line saying the file was read as an ARCSim scene (out), warnings and ignored features (err).
void print_import(const std::string& command, const ArcsimImport& imp, std::ostream& out, std::ostream& err);

}  // namespace loom::experiments
