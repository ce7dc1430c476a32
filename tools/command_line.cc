#include "tools/command_line.h"

#include <charconv>
#include <iostream>
#include <map>
#include <string>

#include "mdp/error.h"

namespace bellman {
namespace po = boost::program_options;
namespace {

constexpr unsigned kHelpLineLength = 100;

// Boost.Program_options fills a message template ("the argument ('%value%')
// for option '%canonical_option%' is invalid") by replacing each placeholder
// until none is left, so an argument that itself holds "%value%" makes what()
// loop forever. This fills the template once, left to right, with the values
// Boost would use; the members are protected, hence the pointers to members
// taken through a derived class.
class SafeMessage : public po::error_with_option_name {
 public:
  static std::string Of(const po::error_with_option_name& error) {
    std::map<std::string, std::string> values =
        error.*&SafeMessage::m_substitutions;
    values["canonical_option"] = error.get_option_name();
    values["prefix"] = (error.*&SafeMessage::get_canonical_option_prefix)();
    // A missing value rewrites a phrase of the template ("option
    // '%canonical_option%'" becomes "option"); both phrases are Boost's.
    std::string text = error.*&SafeMessage::m_error_template;
    for (const auto& [name, phrases] :
         error.*&SafeMessage::m_substitution_defaults) {
      if (!values[name].empty()) continue;
      for (size_t at = text.find(phrases.first); at != std::string::npos;
           at = text.find(phrases.first, at + phrases.second.size())) {
        text.replace(at, phrases.first.size(), phrases.second);
      }
    }
    std::string message;
    for (size_t k = 0; k < text.size();) {
      const size_t end = text[k] == '%' ? text.find('%', k + 1) : k;
      const auto value = end != k && end != std::string::npos
                             ? values.find(text.substr(k + 1, end - k - 1))
                             : values.end();
      if (value != values.end()) {
        message += value->second;
        k = end + 1;
      } else {
        message += text[k++];
      }
    }
    return message;
  }
};

}  // namespace

po::typed_value<std::string>* SeedValue(uint64_t* seed,
                                        const std::string& option) {
  return po::value<std::string>()
      ->default_value(std::to_string(*seed))
      ->notifier([seed, option](const std::string& text) {
        uint64_t value = 0;
        const auto [end, error] =
            std::from_chars(text.data(), text.data() + text.size(), value);
        if (error != std::errc() || end != text.data() + text.size()) {
          throw InvalidInput("--" + option +
                             " must be an integer from 0 to 2^64 - 1, got '" +
                             text + "'");
        }
        *seed = value;
      });
}

po::options_description OptionGroup(const std::string& caption) {
  return po::options_description(caption, kHelpLineLength, kHelpLineLength / 2);
}

namespace {

po::options_description FormatAndFile(OutputOptions& options,
                                      const std::string& text_is) {
  po::options_description output = OptionGroup("Output");
  output.add_options()(
      "format", po::value(&options.format)->default_value(options.format),
      ("text (" + text_is + ") or json (stable fields for scripts, see README)")
          .c_str())("output,o", po::value(&options.output)->value_name("FILE"),
                    "write the result to FILE (complete or not at all) "
                    "instead of standard output");
  return output;
}

}  // namespace

po::options_description OutputDescription(OutputOptions& options) {
  po::options_description output = FormatAndFile(options, "grids for people");
  output.add_options()(
      "timings", po::bool_switch(&options.timings),
      "add wall-clock times to JSON output (off by default, so the same "
      "command and seed give byte-identical JSON)");
  return output;
}

po::options_description ListingOutputDescription(OutputOptions& options) {
  return FormatAndFile(options, "a line each");
}

void CheckOutputFormat(const OutputOptions& options) {
  if (options.format != "text" && options.format != "json") {
    throw InvalidInput("--format must be text or json, got '" + options.format +
                       "'");
  }
}

bool ParseSubcommand(const std::vector<std::string>& args,
                     const po::options_description& options,
                     const std::string& usage, const std::string& about,
                     po::variables_map& variables) {
  po::options_description all = OptionGroup("");
  all.add_options()("help,h", "show this help and exit");
  all.add(options);
  try {
    // No positional arguments: without this empty description Boost drops
    // them silently (`bellman solve foo`, or every option after a `--`).
    const po::positional_options_description no_positional_arguments;
    po::store(po::command_line_parser(args)
                  .options(all)
                  .positional(no_positional_arguments)
                  .run(),
              variables);
    if (variables.count("help")) {
      std::cout << usage << "\n\n" << about << "\n" << all << "\n";
      return false;
    }
    po::notify(variables);
  } catch (const po::error_with_option_name& error) {
    throw po::error(SafeMessage::Of(error));
  }
  return true;
}

}  // namespace bellman
