// The process planner protocol, version 1 (docs/process-protocol.md; schema
// docs/process-protocol.schema.json): encoding of the loop's messages and decoding of the
// planner's replies. Pure functions; no I/O.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "spot/core/planner.hpp"

namespace spot::process {

inline constexpr int kProtocolVersion = 1;

// What every method is told about the world it flies in (the `context` of `hello`).
struct ProcessContext {
  double vehicle_radius_m = 0.3;
  double vehicle_height_m = 0.1;
  // "lidar" or "depth_camera".
  std::string sensor_kind = "lidar";
  double sensing_range_m = 6.0;
  double sensor_mount_height_m = 0.4;
  // The volume the planner may use [m].
  Aabb bounds;
  // The method's hard caps.
  double speed_cap_mps = 1.0;
  double accel_cap_mps2 = 2.0;
  // Planning period the loop calls the planner at [s] (each `plan` carries the latency).
  double period_s = 0.2;
};

// The `hello` request. options_json: the method's options as a JSON object text.
std::string EncodeHello(const std::string& method, std::uint64_t seed, const std::string& options_json,
                        const ProcessContext& context);

// The planner's `hello` reply.
struct HelloReply {
  int protocol = 0;
  std::string name;
  bool wants_cloud = false;
};
// Decode a `hello` reply; false with *error naming the problem.
bool DecodeHelloReply(const std::string& line, HelloReply* reply, std::string* error);

// The `plan` request for `request` (with the cloud when with_cloud).
std::string EncodePlan(const PlanRequest& request, bool with_cloud);

// Decode a `plan` reply to `request` into *result (status, trajectory, modes, message); false with
// *error when the line is not a valid reply: not JSON, wrong shape, a non-finite number, a
// trajectory that does not start at request.start (time within 1e-6 s, position within 1e-3 m).
bool DecodePlanReply(const std::string& line, const PlanRequest& request, PlanResult* result, std::string* error);

// The `bye` message.
std::string EncodeBye();

// A waypoint of the `waypoints` form.
struct Waypoint {
  double t_s = 0.0;
  Vec3 p = Vec3::Zero();
  Vec3 v = Vec3::Zero();
};
// Quintic pieces through the waypoints matching p and v at each, with accelerations: a_start at
// the first, zero at the last, (v[i+1] - v[i-1]) / (t[i+1] - t[i-1]) in between (C2). At least two
// waypoints with strictly increasing times (else an empty trajectory).
PiecewisePolynomial WaypointsToTrajectory(const std::vector<Waypoint>& waypoints, const Vec3& a_start);

// Base64 of the points as n x 3 little-endian float32 (the cloud encoding `f32le-base64`), and back
// (false on a malformed string).
std::string EncodeF32Base64(const std::vector<Vec3>& points);
bool DecodeF32Base64(const std::string& text, std::vector<Vec3>* points);

}  // namespace spot::process
