#include "bellman/worlds/model_file.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include "bellman/mdp/base/strings.h"
#include "bellman/worlds/binary_format.h"
#include "bellman/worlds/cassandra_format.h"
#include "bellman/worlds/csv_format.h"
#include "bellman/worlds/mdp_json.h"
#include "bellman/worlds/petsc_binary.h"

namespace bellman {

ModelFormat FormatOfPath(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) {
    return ModelFormat::kJson;
  }
  std::string extension = path.substr(dot + 1);
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (extension == "mdp" || extension == "pomdp")
    return ModelFormat::kCassandra;
  if (extension == "csv") return ModelFormat::kCsv;
  if (extension == "bmdp") return ModelFormat::kBinary;
  if (extension == "petsc") return ModelFormat::kPetsc;
  return ModelFormat::kJson;
}

const char* FormatName(ModelFormat format) {
  switch (format) {
    case ModelFormat::kCassandra:
      return "cassandra";
    case ModelFormat::kCsv:
      return "csv";
    case ModelFormat::kBinary:
      return "bmdp";
    case ModelFormat::kPetsc:
      return "petsc";
    case ModelFormat::kJson:
      break;
  }
  return "json";
}

bool FormatKeepsDiscount(ModelFormat format) {
  return format != ModelFormat::kCsv;
}

ModelFile ReadModelFile(const std::string& path, double row_sum_tolerance) {
  switch (FormatOfPath(path)) {
    case ModelFormat::kCassandra:
      return ReadCassandra(path, row_sum_tolerance);
    case ModelFormat::kCsv:
      return ReadMdpCsv(path, row_sum_tolerance);
    case ModelFormat::kBinary:
      return ReadBinaryMdp(path, row_sum_tolerance);
    case ModelFormat::kPetsc:
      return ReadPetscMdp(path, row_sum_tolerance);
    case ModelFormat::kJson:
      break;
  }
  return ReadMdpJsonFile(path, row_sum_tolerance);
}

std::string ExactNumber(double value) {
  for (const char* format : {"%.15g", "%.16g"}) {
    const std::string text = internal::StrFormat(format, value);
    if (std::strtod(text.c_str(), nullptr) == value) return text;
  }
  return internal::StrFormat("%.17g", value);
}

}  // namespace bellman
