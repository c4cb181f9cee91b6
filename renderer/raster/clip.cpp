#include "renderer/raster/clip.h"

namespace shadecheck::renderer::raster {

namespace {

/// Inside where n·p + d ≥ 0.
struct HalfSpace {
    Vec3 n;
    double d;
    double distance(const Vec3& p) const { return n.dot(p) + d; }
};

void clip_against(ClipPolygon& poly, const HalfSpace& h) {
    if (poly.count == 0) return;
    ClipPolygon out;
    for (int i = 0; i < poly.count; ++i) {
        const ClipVertex& cur = poly.v[i];
        const ClipVertex& next = poly.v[(i + 1) % poly.count];
        const double dc = h.distance(cur.p), dn = h.distance(next.p);
        // A convex polygon gains at most one vertex per plane; the bound only
        // guards against rounding making a near-degenerate one look concave.
        if (out.count + 2 > kMaxClipVertices) break;
        if (dc >= 0) out.v[out.count++] = cur;
        if ((dc >= 0) != (dn >= 0)) {
            const double s = dc / (dc - dn);
            out.v[out.count++] = {cur.p + s * (next.p - cur.p), cur.b + s * (next.b - cur.b)};
        }
    }
    poly = out;
}

}  // namespace

ClipVolume clip_volume(const CameraModel& camera) {
    return {camera.near(), camera.half_width(), camera.half_height(), camera.orthographic()};
}

bool inside_volume(const Vec3& a, const Vec3& b, const Vec3& c, const ClipVolume& vol) {
    const double gw = vol.guard * vol.half_w, gh = vol.guard * vol.half_h;
    for (const Vec3* p : {&a, &b, &c}) {
        const double sx = vol.orthographic ? gw : gw * p->z();
        const double sy = vol.orthographic ? gh : gh * p->z();
        if (!(p->z() >= vol.near && std::abs(p->x()) <= sx && std::abs(p->y()) <= sy)) return false;
    }
    return true;
}

ClipPolygon clip_triangle(const ClipVertex& a, const ClipVertex& b, const ClipVertex& c,
                          const ClipVolume& vol) {
    ClipPolygon poly;
    poly.v[0] = a;
    poly.v[1] = b;
    poly.v[2] = c;
    poly.count = 3;
    const double gw = vol.guard * vol.half_w, gh = vol.guard * vol.half_h;
    if (inside_volume(a.p, b.p, c.p, vol)) return poly;  // the fast path: nothing to cut
    clip_against(poly, {Vec3(0, 0, 1), -vol.near});
    if (vol.orthographic) {
        clip_against(poly, {Vec3(-1, 0, 0), gw});
        clip_against(poly, {Vec3(1, 0, 0), gw});
        clip_against(poly, {Vec3(0, -1, 0), gh});
        clip_against(poly, {Vec3(0, 1, 0), gh});
    } else {
        clip_against(poly, {Vec3(-1, 0, gw), 0});
        clip_against(poly, {Vec3(1, 0, gw), 0});
        clip_against(poly, {Vec3(0, -1, gh), 0});
        clip_against(poly, {Vec3(0, 1, gh), 0});
    }
    return poly;
}

}  // namespace shadecheck::renderer::raster
