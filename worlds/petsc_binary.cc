#include "bellman/worlds/petsc_binary.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/read_file.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/worlds/model_sources.h"

namespace bellman {
namespace {

using internal::ByteSource;
using internal::StrFormat;
using Json = nlohmann::json;
using ull = unsigned long long;

constexpr int32_t kMatClassId = 1211216;
constexpr int32_t kVecClassId = 1211214;
constexpr const char* kFormatName = "bellman-petsc";
constexpr int kVersion = 1;
constexpr int64_t kEntriesPerPiece = 1 << 16;

[[noreturn]] void Fail(const ByteSource& source, const std::string& message) {
  throw InvalidInput(source.name() + ": " + message);
}

int32_t ReadInt(const ByteSource& source, uint64_t offset) {
  int32_t value;
  internal::ReadValues(source, offset, std::endian::big, &value, 1);
  return value;
}

// The class id at the start of `source`, which must be `expected`.
void CheckClassId(const ByteSource& source, int32_t expected,
                  const char* what) {
  if (source.Size() < 4) {
    Fail(source, StrFormat("truncated: the file ends at byte %llu, inside "
                           "the class id of a PETSc %s",
                           static_cast<ull>(source.Size()), what));
  }
  const int32_t id = ReadInt(source, 0);
  if (id != expected) {
    Fail(source,
         StrFormat("not a PETSc binary %s: its class id is %d%s, not %d "
                   "(%s_FILE_CLASSID)",
                   what, id,
                   id == kMatClassId   ? " (a matrix's)"
                   : id == kVecClassId ? " (a vector's)"
                                       : "",
                   expected, expected == kMatClassId ? "MAT" : "VEC"));
  }
}

// The sections of a file in order: a message for a file too short or, when
// they are all of it (`complete`), too long, before anything of their size
// is allocated.
void CheckSections(
    const ByteSource& source,
    std::initializer_list<std::pair<const char*, uint64_t>> sections,
    bool complete = true) {
  uint64_t at = 0;
  for (const auto& [name, bytes] : sections) {
    if (at + bytes > source.Size()) {
      Fail(source,
           StrFormat("truncated: the file ends at byte %llu, inside "
                     "the %s (bytes %llu to %llu)",
                     static_cast<ull>(source.Size()), name,
                     static_cast<ull>(at), static_cast<ull>(at + bytes)));
    }
    at += bytes;
  }
  if (complete && at < source.Size()) {
    Fail(source,
         StrFormat("%llu bytes after the end of its data at byte "
                   "%llu: one object a file",
                   static_cast<ull>(source.Size() - at), static_cast<ull>(at)));
  }
}

// What the sidecar says.
struct Sidecar {
  int num_states = 0;
  int num_actions = 0;
  std::string matrix;
  std::string rewards;
  std::vector<int> terminal;
  // rho's nonzero entries as given (repeats add); none: state 0. Kept as
  // pairs until the files have shown that S states are real.
  std::vector<std::pair<int, double>> start;
  std::optional<double> discount;
  std::vector<std::string> state_names;
  std::vector<std::string> action_names;
};

class SidecarReader {
 public:
  explicit SidecarReader(const std::string& source) : source_(source) {}

  [[noreturn]] void Fail(const std::string& message) const {
    throw InvalidInput(source_ + ": " + message);
  }

  Sidecar Read(std::string_view text) const {
    Json document;
    try {
      document = Json::parse(text);
    } catch (const Json::exception& error) {
      Fail(std::string("not valid JSON: ") + error.what());
    }
    if (!document.is_object()) Fail("the sidecar must be a JSON object");
    for (const auto& item : document.items()) {
      const std::string& key = item.key();
      static const char* const kKeys[] = {
          "format",   "version",     "states",      "actions",
          "matrix",   "rewards",     "terminal",    "start",
          "discount", "state_names", "action_names"};
      if (std::find_if(std::begin(kKeys), std::end(kKeys),
                       [&](const char* known) { return key == known; }) ==
          std::end(kKeys)) {
        Fail("unknown key \"" + key + "\"");
      }
    }
    if (!document.contains("format") || document["format"] != kFormatName) {
      Fail(std::string("\"format\" must be \"") + kFormatName + "\"");
    }
    if (!document.contains("version") || document["version"] != kVersion) {
      Fail(StrFormat("\"version\" must be %d", kVersion));
    }
    Sidecar sidecar;
    sidecar.num_states = Count(document, "states");
    sidecar.num_actions = Count(document, "actions");
    sidecar.matrix = Path(document, "matrix");
    sidecar.rewards = Path(document, "rewards");
    const int S = sidecar.num_states;
    if (document.contains("terminal")) {
      const Json& terminal = document["terminal"];
      if (!terminal.is_array()) Fail("\"terminal\" must be an array of states");
      for (size_t k = 0; k < terminal.size(); ++k) {
        sidecar.terminal.push_back(
            Index(terminal[k], S, StrFormat("terminal[%zu]", k)));
      }
    }
    if (document.contains("start")) {
      const Json& start = document["start"];
      if (!start.is_array()) {
        Fail("\"start\" must be an array of [state, probability] pairs");
      }
      for (size_t k = 0; k < start.size(); ++k) {
        const std::string place = StrFormat("start[%zu]", k);
        if (!start[k].is_array() || start[k].size() != 2 ||
            !start[k][1].is_number()) {
          Fail(place + " must be a pair [state, probability]");
        }
        const int s = Index(start[k][0], S, place);
        sidecar.start.emplace_back(s, start[k][1].get<double>());
      }
    }
    if (document.contains("discount")) {
      const Json& discount = document["discount"];
      if (!discount.is_number() ||
          !(discount.get<double>() >= 0.0 && discount.get<double>() <= 1.0)) {
        Fail("\"discount\" must be a number in [0, 1]");
      }
      sidecar.discount = discount.get<double>();
    }
    sidecar.state_names = Names(document, "state_names");
    sidecar.action_names = Names(document, "action_names");
    return sidecar;
  }

 private:
  int Count(const Json& document, const char* key) const {
    if (!document.contains(key) || !document[key].is_number_integer() ||
        document[key].get<int64_t>() < 1 ||
        document[key].get<int64_t>() > std::numeric_limits<int32_t>::max()) {
      Fail(StrFormat("\"%s\" must be an integer in [1, 2^31 - 1]", key));
    }
    return document[key].get<int>();
  }
  std::string Path(const Json& document, const char* key) const {
    if (!document.contains(key) || !document[key].is_string() ||
        document[key].get<std::string>().empty()) {
      Fail(StrFormat("\"%s\" must name a file", key));
    }
    return document[key].get<std::string>();
  }
  int Index(const Json& value, int end, const std::string& place) const {
    if (!value.is_number_integer() || value.get<int64_t>() < 0 ||
        value.get<int64_t>() >= end) {
      Fail(
          StrFormat("%s must be a state index in [0, %d)", place.c_str(), end));
    }
    return value.get<int>();
  }
  std::vector<std::string> Names(const Json& document, const char* key) const {
    std::vector<std::string> names;
    if (!document.contains(key)) return names;
    const Json& list = document[key];
    if (!list.is_array()) Fail(StrFormat("\"%s\" must be an array", key));
    for (size_t k = 0; k < list.size(); ++k) {
      if (!list[k].is_string()) {
        Fail(StrFormat("%s[%zu] must be a string", key, k));
      }
      names.push_back(list[k].get<std::string>());
    }
    return names;
  }

  std::string source_;
};

ModelFile ReadModel(const Sidecar& sidecar, const std::string& source,
                    const ByteSource& matrix, const ByteSource& rewards,
                    double row_sum_tolerance) {
  const int S = sidecar.num_states;
  const int A = sidecar.num_actions;
  const int64_t num_rows = static_cast<int64_t>(S) * A;
  if (num_rows > std::numeric_limits<int32_t>::max() - 1) {
    throw InvalidInput(StrFormat(
        "%s: %d states x %d actions is more rows than a PETSc matrix of "
        "32-bit indices has (2^31 - 1)",
        source.c_str(), S, A));
  }

  CheckClassId(rewards, kVecClassId, "vector");
  CheckSections(rewards, {{"header", 8}}, false);
  const int32_t length = ReadInt(rewards, 4);
  if (length != num_rows) {
    Fail(rewards, StrFormat("a vector of %d entries, but the sidecar's %d "
                            "states x %d actions need %lld",
                            length, S, A, static_cast<long long>(num_rows)));
  }
  CheckSections(rewards,
                {{"header", 8}, {"values", 8 * static_cast<uint64_t>(length)}});
  std::vector<double> reward(static_cast<size_t>(num_rows));
  internal::ReadValues(rewards, 8, std::endian::big, reward.data(),
                       reward.size());

  CheckClassId(matrix, kMatClassId, "matrix");
  CheckSections(matrix, {{"header", 16}}, false);
  const int32_t M = ReadInt(matrix, 4);
  const int32_t N = ReadInt(matrix, 8);
  const int32_t nz = ReadInt(matrix, 12);
  if (M != num_rows || N != S) {
    Fail(matrix,
         StrFormat("a %d x %d matrix, but the sidecar's %d states and %d "
                   "actions need %lld x %d (row s*A + a is P(.|s,a))",
                   M, N, S, A, static_cast<long long>(num_rows), S));
  }
  if (nz < 0) {
    Fail(matrix, StrFormat("%d nonzeros: a matrix stored in a special format, "
                           "which only PETSc reads",
                           nz));
  }
  const uint64_t lengths_at = 16;
  const uint64_t columns_at = lengths_at + 4 * static_cast<uint64_t>(M);
  const uint64_t values_at = columns_at + 4 * static_cast<uint64_t>(nz);
  CheckSections(matrix, {{"header", 16},
                         {"row lengths", 4 * static_cast<uint64_t>(M)},
                         {"column indices", 4 * static_cast<uint64_t>(nz)},
                         {"values", 8 * static_cast<uint64_t>(nz)}});
  std::vector<int32_t> row_lengths(static_cast<size_t>(M));
  internal::ReadValues(matrix, lengths_at, std::endian::big, row_lengths.data(),
                       row_lengths.size());
  int64_t total = 0;
  for (int32_t r = 0; r < M; ++r) {
    if (row_lengths[r] < 0 || row_lengths[r] > N) {
      Fail(matrix,
           StrFormat("row %d has length %d, not in [0, %d] (byte %llu)", r,
                     row_lengths[r], N, static_cast<ull>(lengths_at + 4 * r)));
    }
    total += row_lengths[r];
  }
  if (total != nz) {
    Fail(matrix, StrFormat("the row lengths add up to %lld, not the header's "
                           "%d nonzeros",
                           static_cast<long long>(total), nz));
  }
  CheckFitsInMemory(24.0 * nz + 16.0 * static_cast<double>(num_rows) + 48.0 * S,
                    source,
                    StrFormat("its model of %d states and %d "
                              "transitions",
                              S, nz));

  MdpBuilder builder(S, A);
  builder.SetContext(source);
  builder.SetRowSumTolerance(row_sum_tolerance);
  builder.Reserve(nz);
  std::vector<uint8_t> terminal(static_cast<size_t>(S), 0);
  for (const int s : sidecar.terminal) {
    terminal[s] = 1;
    builder.SetTerminal(s);
  }
  std::vector<int32_t> columns;
  std::vector<double> values;
  int64_t entry = 0;
  for (int32_t r = 0; r < M;) {
    // Whole rows of at most kEntriesPerPiece entries (or one longer row).
    int32_t end = r;
    int64_t count = 0;
    do {
      count += row_lengths[end++];
    } while (end < M && count + row_lengths[end] <= kEntriesPerPiece);
    columns.resize(static_cast<size_t>(count));
    values.resize(static_cast<size_t>(count));
    internal::ReadValues(matrix, columns_at + 4 * entry, std::endian::big,
                         columns.data(), columns.size());
    internal::ReadValues(matrix, values_at + 8 * entry, std::endian::big,
                         values.data(), values.size());
    size_t k = 0;
    for (; r < end; ++r) {
      const int s = r / A;
      const int a = r % A;
      double sum = 0.0;
      for (int32_t i = 0; i < row_lengths[r]; ++i, ++k) {
        const int32_t column = columns[k];
        const ull byte = columns_at + 4 * (entry + k);
        if (column < 0 || column >= N) {
          Fail(matrix, StrFormat("row %d (state %d, action %d): column %d out "
                                 "of range [0, %d) (byte %llu)",
                                 r, s, a, column, N, byte));
        }
        if (terminal[s]) {
          // The absorbing self-loop that tools without a terminal flag
          // write; nothing else.
          if (column != s) {
            Fail(matrix, StrFormat("row %d: state %d is terminal (the "
                                   "sidecar says) but moves to state %d "
                                   "(byte %llu)",
                                   r, s, column, byte));
          }
          if (!(values[k] >= 0.0 && values[k] <= 1.0)) {
            Fail(matrix,
                 StrFormat("row %d (state %d, action %d): "
                           "probability %s is not in [0, 1] (byte "
                           "%llu)",
                           r, s, a, internal::FormatNumber(values[k]).c_str(),
                           static_cast<ull>(values_at + 8 * (entry + k))));
          }
          sum += values[k];
          continue;
        }
        builder.AddTransition(s, a, column, values[k], reward[r]);
      }
      if (terminal[s]) {
        if (reward[r] != 0.0) {
          Fail(rewards,
               StrFormat("entry %d: state %d is terminal, but its "
                         "reward for action %d is %s, not 0",
                         r, s, a, internal::FormatNumber(reward[r]).c_str()));
        }
        if (row_lengths[r] > 0) builder.CheckRowSum(s, a, sum);
      }
    }
    entry += count;
  }
  if (!sidecar.start.empty()) {
    std::vector<double> start(static_cast<size_t>(S), 0.0);
    for (const auto& [s, p] : sidecar.start) start[s] += p;
    builder.SetStartDistribution(std::move(start));
  }
  if (!sidecar.state_names.empty()) builder.SetStateNames(sidecar.state_names);
  if (!sidecar.action_names.empty()) {
    builder.SetActionNames(sidecar.action_names);
  }
  return ModelFile(std::move(builder).Build(), sidecar.discount, {});
}

// The folder of `path` with its slash ("" for a bare name).
std::string FolderOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? "" : path.substr(0, slash + 1);
}

std::string FileName(const std::string& path) {
  return path.substr(path.find_last_of('/') + 1);
}

}  // namespace

PetscPaths PetscPathsOf(const std::string& sidecar_path) {
  constexpr std::string_view kExtension = ".petsc";
  std::string lower = sidecar_path;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (lower.size() <= kExtension.size() || !lower.ends_with(kExtension) ||
      lower[lower.size() - kExtension.size() - 1] == '/') {
    throw InvalidInput(
        "the PETSc format's sidecar is a file STEM.petsc, beside STEM.P and "
        "STEM.r; got '" +
        sidecar_path + "'");
  }
  const std::string stem =
      sidecar_path.substr(0, sidecar_path.size() - kExtension.size());
  return {sidecar_path, stem + ".P", stem + ".r"};
}

void WritePetscMatrix(const Mdp& mdp, const ByteSink& sink) {
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  const std::span<const int32_t> offsets = mdp.row_offsets();
  internal::ChunkedWriter out(sink, std::endian::big);
  out.Put<int32_t>(kMatClassId);
  out.Put<int32_t>(static_cast<int32_t>(static_cast<int64_t>(S) * A));
  out.Put<int32_t>(S);
  out.Put<int32_t>(static_cast<int32_t>(mdp.num_entries()));
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < A; ++a) {
      const int64_t row = mdp.row(s, a);
      out.Put<int32_t>(offsets[row + 1] - offsets[row]);
    }
  }
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < A; ++a) {
      const int64_t row = mdp.row(s, a);
      out.PutArray(mdp.next_states().subspan(offsets[row],
                                             offsets[row + 1] - offsets[row]));
    }
  }
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < A; ++a) {
      const int64_t row = mdp.row(s, a);
      out.PutArray(mdp.probabilities().subspan(
          offsets[row], offsets[row + 1] - offsets[row]));
    }
  }
  out.Flush();
}

void WritePetscRewards(const Mdp& mdp, const ByteSink& sink) {
  const int S = mdp.num_states();
  const int A = mdp.num_actions();
  internal::ChunkedWriter out(sink, std::endian::big);
  out.Put<int32_t>(kVecClassId);
  out.Put<int32_t>(static_cast<int32_t>(static_cast<int64_t>(S) * A));
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < A; ++a) out.Put<double>(mdp.expected_reward(s, a));
  }
  out.Flush();
}

std::string WritePetscSidecar(const Mdp& mdp, std::optional<double> discount,
                              const PetscPaths& paths) {
  const int S = mdp.num_states();
  Json terminal = Json::array();
  Json start = Json::array();
  Json state_names = Json::array();
  Json action_names = Json::array();
  for (int s = 0; s < S; ++s) {
    if (mdp.is_terminal(s)) terminal.push_back(s);
    if (mdp.start_distribution()[s] != 0.0) {
      start.push_back(Json::array({s, mdp.start_distribution()[s]}));
    }
    state_names.push_back(mdp.state_name(s));
  }
  for (int a = 0; a < mdp.num_actions(); ++a) {
    action_names.push_back(mdp.action_name(a));
  }
  const auto dump = [](const Json& value) {
    return value.dump(-1, ' ', false, Json::error_handler_t::replace);
  };
  std::string out = StrFormat(
      "{\n  \"format\": \"%s\",\n  \"version\": %d,\n  \"states\": %d,\n  "
      "\"actions\": %d,\n",
      kFormatName, kVersion, S, mdp.num_actions());
  out += "  \"matrix\": " + dump(FileName(paths.matrix)) + ",\n";
  out += "  \"rewards\": " + dump(FileName(paths.rewards)) + ",\n";
  out += "  \"terminal\": " + dump(terminal) + ",\n";
  out += "  \"start\": " + dump(start) + ",\n";
  if (discount) out += "  \"discount\": " + dump(Json(*discount)) + ",\n";
  out += "  \"state_names\": " + dump(state_names) + ",\n";
  out += "  \"action_names\": " + dump(action_names) + "\n}\n";
  return out;
}

ModelFile ReadPetscMdp(const std::string& path, double row_sum_tolerance) {
  const Sidecar sidecar = SidecarReader(path).Read(ReadWholeFile(path, "MDP"));
  const auto beside = [&](const std::string& name) {
    return name.front() == '/' ? name : FolderOf(path) + name;
  };
  return ReadModel(sidecar, path,
                   ByteSource::File(beside(sidecar.matrix), "PETSc matrix"),
                   ByteSource::File(beside(sidecar.rewards), "PETSc vector"),
                   row_sum_tolerance);
}

ModelFile ParsePetscMdp(std::string_view sidecar, std::string_view matrix,
                        std::string_view rewards, const std::string& source,
                        double row_sum_tolerance) {
  return ReadModel(SidecarReader(source).Read(sidecar), source,
                   ByteSource::Memory(matrix, source + ".P"),
                   ByteSource::Memory(rewards, source + ".r"),
                   row_sum_tolerance);
}

}  // namespace bellman
