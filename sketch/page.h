// `drape sketch new`: one self-contained HTML page (inline script, style and
// pictures; nothing fetched) on which a user lays a reference picture over
// the body, draws the five strokes and saves them as JSON in body
// coordinates (docs/sketch.md).
#pragma once
#include <string>

#include "sketch/interpret.h"
#include "sketch/strokes.h"
#include "sketch/views.h"

namespace drape::sketch {

// The page for `views` (rendered from the body the strokes will be read
// against); `ref` is written into the saved JSON so that `drape sketch`
// finds the same body. Returns false with `error` when a view cannot be
// encoded.
bool make_page(const BodyViews& views, const SketchBody& body, const SketchBodyRef& ref, std::string* html,
               std::string* error);

// Standard base64 with padding (for the inline pictures).
std::string base64(const std::string& bytes);

}  // namespace drape::sketch
