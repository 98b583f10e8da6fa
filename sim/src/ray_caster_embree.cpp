// SPDX-License-Identifier: GPL-3.0-or-later
// The Embree 3 backend (only compiled when CMake found embree; Debian ships it for amd64 only).
#include "ray_caster_impl.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>

namespace manhole::sim {
namespace {

/// A little beyond the limit: the exact double distance decides (RayCaster::cast), not the float one.
float far_limit(double max_distance_m) {
  return max_distance_m < 1e30 ? static_cast<float>(max_distance_m * (1.0 + 1e-5) + 1e-5)
                               : std::numeric_limits<float>::infinity();
}

class EmbreeBackend final : public RayCaster::Impl {
 public:
  EmbreeBackend() = default;
  EmbreeBackend(const EmbreeBackend&) = delete;
  EmbreeBackend& operator=(const EmbreeBackend&) = delete;
  ~EmbreeBackend() override {
    if (scene_) rtcReleaseScene(scene_);
    if (device_) rtcReleaseDevice(device_);
  }

  bool build(const TriangleMesh& input, std::string& error) {
    // One build thread: the world is a few thousand triangles, and the simulator's own threads do the queries.
    device_ = rtcNewDevice("threads=1");
    if (!device_) {
      error = "rtcNewDevice failed (" + std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")";
      return false;
    }
    scene_ = rtcNewScene(device_);
    // Robust mode makes the triangle test watertight: a ray through an edge shared by two triangles
    // of a wall does not slip between them. High quality: the scene is static and queried ~10^5 times/frame.
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    if (!input.triangles.empty()) {
      RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                            3 * sizeof(float), input.vertices.size()));
      auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned), input.triangles.size()));
      if (!v || !idx) {
        rtcReleaseGeometry(geom);
        error = "cannot allocate the geometry buffers";
        return false;
      }
      for (std::size_t i = 0; i < input.vertices.size(); ++i)
        for (int k = 0; k < 3; ++k) v[3 * i + static_cast<std::size_t>(k)] = static_cast<float>(input.vertices[i][k]);
      for (std::size_t i = 0; i < input.triangles.size(); ++i)
        for (std::size_t k = 0; k < 3; ++k) idx[3 * i + k] = input.triangles[i][k];
      rtcCommitGeometry(geom);
      rtcAttachGeometry(scene_, geom);
      rtcReleaseGeometry(geom);
    }
    rtcCommitScene(scene_);
    if (const RTCError e = rtcGetDeviceError(device_); e != RTC_ERROR_NONE) {
      error = "scene build failed (" + std::to_string(static_cast<int>(e)) + ")";
      return false;
    }
    return true;
  }

  std::optional<BackendHit> first_hit(const Eigen::Vector3d& origin_m, const Eigen::Vector3d& direction,
                                      double max_distance_m) const override {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    std::memset(&rh, 0, sizeof rh);
    rh.ray.org_x = static_cast<float>(origin_m.x());
    rh.ray.org_y = static_cast<float>(origin_m.y());
    rh.ray.org_z = static_cast<float>(origin_m.z());
    rh.ray.dir_x = static_cast<float>(direction.x());
    rh.ray.dir_y = static_cast<float>(direction.y());
    rh.ray.dir_z = static_cast<float>(direction.z());
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = far_limit(max_distance_m);
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    return BackendHit{rh.hit.primID, static_cast<double>(rh.ray.tfar)};
  }

  // Packets of 8 (SSE/AVX/AVX-512 paths inside Embree): the rays of neighbouring pixels are
  // coherent, so a packet shares most of its BVH traversal.
  void first_hits(const Eigen::Vector3d* origins_m, const Eigen::Vector3d* directions, std::size_t n,
                  double max_distance_m, std::optional<BackendHit>* out) const override {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    const float tfar = far_limit(max_distance_m);
    for (std::size_t first = 0; first < n; first += 8) {
      alignas(32) int valid[8];
      alignas(32) RTCRayHit8 rh;
      std::memset(&rh, 0, sizeof rh);
      const std::size_t m = std::min<std::size_t>(8, n - first);
      for (std::size_t k = 0; k < 8; ++k) {
        valid[k] = k < m ? -1 : 0;
        const std::size_t i = first + std::min(k, m - 1);
        rh.ray.org_x[k] = static_cast<float>(origins_m[i].x());
        rh.ray.org_y[k] = static_cast<float>(origins_m[i].y());
        rh.ray.org_z[k] = static_cast<float>(origins_m[i].z());
        rh.ray.dir_x[k] = static_cast<float>(directions[i].x());
        rh.ray.dir_y[k] = static_cast<float>(directions[i].y());
        rh.ray.dir_z[k] = static_cast<float>(directions[i].z());
        rh.ray.tnear[k] = 0.0f;
        rh.ray.tfar[k] = tfar;
        rh.ray.mask[k] = 0xFFFFFFFFu;
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect8(valid, scene_, &context, &rh);
      for (std::size_t k = 0; k < m; ++k) {
        if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) out[first + k] = std::nullopt;
        else out[first + k] = BackendHit{rh.hit.primID[k], static_cast<double>(rh.ray.tfar[k])};
      }
    }
  }

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
};

}  // namespace

std::unique_ptr<RayCaster::Impl> make_embree_backend(const TriangleMesh& mesh, std::string& error) {
  auto backend = std::make_unique<EmbreeBackend>();
  if (!backend->build(mesh, error)) return nullptr;
  return backend;
}

}  // namespace manhole::sim
