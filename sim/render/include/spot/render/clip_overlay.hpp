// What a clip frame shows on top of the rendered scene, drawn into the image (no font library):
// a time bar along the bottom edge spanning the whole trial, each column coloured by the planner
// mode at its time (Initial blue, Incremental green, Backup orange, hover grey), light grey after
// "now", a black cursor at now, ticks every second (taller every 5 s) and a red column at the
// collision instant; a square in the top-left corner in the current mode's colour; and a red ring
// with a red centre dot at the projected contact point from the collision instant on.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "spot/core/types.hpp"
#include "spot/render/image.hpp"
#include "spot/render/scene.hpp"

namespace spot::render {

// Planner modes as drawn (names of to_string(PlannerMode) map onto these).
enum class ClipMode { kIdle, kInitial, kIncremental, kBackup, kHover, kGoalReached, kOther };
// "initial" -> kInitial, ..., anything unknown -> kOther.
ClipMode ParseClipMode(std::string_view name);
// The colour of a mode on the bar and in the corner square (all in ClipPaletteColors).
Rgba ModeColor(ClipMode mode);

// Colours of the overlay (exact palette entries, gif.hpp ClipPaletteColors).
inline constexpr Rgba kCollisionRed{1.0f, 0.0f, 0.0f, 1.0f};
inline constexpr Rgba kOverlayBlack{0.0f, 0.0f, 0.0f, 1.0f};
inline constexpr Rgba kOverlayWhite{1.0f, 1.0f, 1.0f, 1.0f};
inline constexpr Rgba kOverlayFuture{0.80f, 0.80f, 0.80f, 1.0f};

// A mode held over [t0_s, t1_s).
struct ModeSpan {
  double t0_s = 0.0;
  double t1_s = 0.0;
  ClipMode mode = ClipMode::kIdle;
};

// The trial-wide part of the overlay (the same for every frame of a clip).
struct ClipTimeline {
  // Time the bar spans [s] (the whole trial: 0 to the trace's end).
  double t0_s = 0.0;
  double t1_s = 1.0;
  // Modes in time order (gaps are drawn as idle).
  std::vector<ModeSpan> modes;
  // The collision instant [s] and the contact point [m] (world), when the trial collided.
  std::optional<double> collision_t_s;
  std::optional<Vec3> contact_p_world;
};

// Height of the time bar for an image height [px] (at least 8).
int TimeBarHeightPx(int image_height_px);

// The mode at time t (idle before the first span).
ClipMode ModeAt(const ClipTimeline& timeline, double t_s);

// Draw the bar, the cursor at t_s and the corner square into *image.
void DrawTimeBar(const ClipTimeline& timeline, double t_s, Image* image);

// Draw the collision mark centred on pixel (x right, y down; pixel centres at +0.5): a red ring
// of radius radius_px with a white outline and a filled red centre dot of radius radius_px / 3.
void DrawCollisionMarker(const Vec2& pixel, int radius_px, Image* image);

}  // namespace spot::render
