#include "spot/render/scene.hpp"

#include <algorithm>
#include <cmath>

namespace spot::render {

const char* to_string(View v) {
  switch (v) {
    case View::kTop: return "top";
    case View::kChase: return "chase";
  }
  return "unknown";
}

bool ParseView(std::string_view name, View* out) {
  if (name == "top") {
    *out = View::kTop;
    return true;
  }
  if (name == "chase") {
    *out = View::kChase;
    return true;
  }
  return false;
}

Rgba TimeColor(double s) {
  // Five stops of the viridis ramp (dark blue -> teal -> green -> yellow), linearly interpolated:
  // ordered in lightness, so "later" reads as "brighter" even in grey.
  static constexpr float kStops[5][3] = {{0.267f, 0.005f, 0.329f},
                                         {0.229f, 0.322f, 0.546f},
                                         {0.128f, 0.567f, 0.551f},
                                         {0.369f, 0.789f, 0.383f},
                                         {0.993f, 0.906f, 0.144f}};
  if (!std::isfinite(s)) s = 0.0;
  s = std::clamp(s, 0.0, 1.0) * 4.0;
  const int i = std::min(static_cast<int>(s), 3);
  const float f = static_cast<float>(s - i);
  Rgba c;
  c.r = kStops[i][0] + f * (kStops[i + 1][0] - kStops[i][0]);
  c.g = kStops[i][1] + f * (kStops[i + 1][1] - kStops[i][1]);
  c.b = kStops[i][2] + f * (kStops[i + 1][2] - kStops[i][2]);
  c.a = 1.0f;
  return c;
}

}  // namespace spot::render
