#ifndef BELLMAN_TOOLS_DRAWING_PICTURE_FORMAT_H_
#define BELLMAN_TOOLS_DRAWING_PICTURE_FORMAT_H_

#include <functional>
#include <string>

namespace bellman {

// Pictures are PNG (cairo's image surface) or SVG (written directly, so that
// each shape is one element a script can find). Both come from one drawing
// routine over a small canvas interface, so the two formats show the same
// picture.
enum class PictureFormat { kPng, kSvg };

// The format named by a file's extension (.png or .svg, any case). Throws
// InvalidInput naming the path otherwise.
PictureFormat PictureFormatOfPath(const std::string& path);

class OutputFiles;
// Sets the output `option` of `outputs`, a picture file, to the bytes `draw`
// makes in the format of its path's extension; e.g. SetPicture(outputs,
// "--plot", [&](PictureFormat f) { return DrawGridPicture(mdp, picture, f);
// }). Throws InvalidInput for an unknown extension before drawing anything.
void SetPicture(OutputFiles& outputs, const std::string& option,
                const std::function<std::string(PictureFormat)>& draw);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_DRAWING_PICTURE_FORMAT_H_
