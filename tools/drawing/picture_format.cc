#include "bellman/tools/drawing/picture_format.h"

#include <algorithm>
#include <cctype>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/process/atomic_file.h"

namespace bellman {

PictureFormat PictureFormatOfPath(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  std::string extension = dot == std::string::npos ? "" : path.substr(dot + 1);
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (extension == "png") return PictureFormat::kPng;
  if (extension == "svg") return PictureFormat::kSvg;
  throw InvalidInput(internal::StrFormat(
      "%s: a picture file must end in .png or .svg", path.c_str()));
}

void SetPicture(OutputFiles& outputs, const std::string& option,
                const std::function<std::string(PictureFormat)>& draw) {
  outputs.Set(option, draw(PictureFormatOfPath(outputs.path(option))));
}

}  // namespace bellman
