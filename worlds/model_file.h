#ifndef BELLMAN_WORLDS_MODEL_FILE_H_
#define BELLMAN_WORLDS_MODEL_FILE_H_

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bellman/mdp/mdp.h"

namespace bellman {

// A model with what its file says beside it: the discount it declares (the
// Cassandra format's `discount:`), which `bellman solve` takes as the default
// of --gamma, and what the reader has to tell the user without failing (a
// POMDP's observations ignored), one line each, for the tools to print.
struct ModelFile {
  // A model without a discount or warnings, as the worlds and JSON files
  // give.
  ModelFile(Mdp model)  // NOLINT(google-explicit-constructor)
      : mdp(std::move(model)) {}
  ModelFile(Mdp model, std::optional<double> file_discount,
            std::vector<std::string> file_warnings)
      : mdp(std::move(model)),
        discount(file_discount),
        warnings(std::move(file_warnings)) {}

  Mdp mdp;
  std::optional<double> discount;
  std::vector<std::string> warnings;
};

// The file formats --mdp reads, chosen by the file's extension in any case:
// .mdp and .pomdp are the Cassandra text format (worlds/cassandra_format.h),
// .csv the CSV of s,a,s',p,r rows (worlds/csv_format.h), .bmdp Bellman's
// binary format (worlds/binary_format.h), .petsc the sidecar of PETSc
// binary files (worlds/petsc_binary.h), and any other name Bellman's JSON
// format (worlds/mdp_json.h).
enum class ModelFormat { kJson, kCassandra, kCsv, kBinary, kPetsc };
ModelFormat FormatOfPath(const std::string& path);
// "json", "cassandra", "csv", "bmdp", "petsc": the names `bellman convert
// --to` takes.
const char* FormatName(ModelFormat format);
// Whether the format holds a discount (JSON's optional "discount", Cassandra's
// `discount:`, the binary formats' header and sidecar): all but CSV.
bool FormatKeepsDiscount(ModelFormat format);

// Reads the file at `path` in the format its extension names. Throws
// InvalidInput as each reader does (ProbabilitySumError for a row outside
// the tolerance).
ModelFile ReadModelFile(const std::string& path,
                        double row_sum_tolerance = 1e-9);

// The shortest of %.15g, %.16g and %.17g that reads back as `value`: how
// the text writers put numbers, so that 0.95 stays 0.95 and every double
// survives a round trip.
std::string ExactNumber(double value);

}  // namespace bellman

#endif  // BELLMAN_WORLDS_MODEL_FILE_H_
