/* Deferred shading of one pixel, valid C++ and GLSL 4.50 (shared by the CPU and GL
   renderers). The includer binds the per-pixel inputs:
     SSV_T(i)         hit parameter of pixel i (negative: miss)
     SSV_D(i, a)      component a of pixel i's primary ray direction (grid space)
     SSV_AXIS(i)      axis of the face the primary ray entered its voxel through (3: none)
     SSV_LIT(i)       1 if the light reaches the pixel's hit point (shadow ray unblocked)
   The normal is estimated in screen space from depth: on each image axis the neighbour
   with the smaller depth jump is used (a discontinuity-preserving one-sided difference);
   where both jump by more than a few voxels the voxel face normal is used instead. */

SSV_TFUNC float ssv_pos(uint i, int a, float o0, float o1, float o2) {
  float o = a == 0 ? o0 : (a == 1 ? o1 : o2);
  SSV_PRECISE float p = o + SSV_T(i) * SSV_D(i, a);
  return p;
}

SSV_TFUNC uint ssv_pack_rgb(float r, float g, float b) {
  uint R = uint(clamp(r, 0.0, 1.0) * 255.0 + 0.5);
  uint G = uint(clamp(g, 0.0, 1.0) * 255.0 + 0.5);
  uint B = uint(clamp(b, 0.0, 1.0) * 255.0 + 0.5);
  return R | (G << 8u) | (B << 16u) | (255u << 24u);
}

/* o: camera origin in grid space; l: light position in grid space. */
SSV_TFUNC uint ssv_shade(uint x, uint y, uint w, uint h, float o0, float o1, float o2, float l0, float l1, float l2) {
  uint i = y * w + x;
  if (SSV_T(i) < 0.0) {
    float s = 0.55 + 0.35 * float(y) / float(h);
    return ssv_pack_rgb(s * 0.80, s * 0.86, s);
  }
  float p[3];
  float e[2][3];
  bool ok = true;
  for (int a = 0; a < 3; ++a) p[a] = ssv_pos(i, a, o0, o1, o2);
  for (int k = 0; k < 2; ++k) {
    uint lo_i = i;
    uint hi_i = i;
    if (k == 0) {
      if (x > 0u) lo_i = i - 1u;
      if (x + 1u < w) hi_i = i + 1u;
    } else {
      if (y > 0u) lo_i = i - w;
      if (y + 1u < h) hi_i = i + w;
    }
    float t0 = SSV_T(i);
    float jl = (lo_i != i && SSV_T(lo_i) >= 0.0) ? abs(SSV_T(lo_i) - t0) : 1e30;
    float jh = (hi_i != i && SSV_T(hi_i) >= 0.0) ? abs(SSV_T(hi_i) - t0) : 1e30;
    uint j = jh <= jl ? hi_i : lo_i;
    float sgn = jh <= jl ? 1.0 : -1.0;
    float q[3];
    for (int a = 0; a < 3; ++a) q[a] = ssv_pos(j, a, o0, o1, o2);
    float dist = sqrt((q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) + (q[2] - p[2]) * (q[2] - p[2]));
    if (min(jl, jh) > 1e29 || dist > 3.0) ok = false;
    for (int a = 0; a < 3; ++a) e[k][a] = sgn * (q[a] - p[a]);
  }
  float n[3];
  n[0] = e[0][1] * e[1][2] - e[0][2] * e[1][1];
  n[1] = e[0][2] * e[1][0] - e[0][0] * e[1][2];
  n[2] = e[0][0] * e[1][1] - e[0][1] * e[1][0];
  float len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (!ok || len < 1e-12) {
    uint ax = SSV_AXIS(i);
    for (int a = 0; a < 3; ++a) n[a] = 0.0;
    if (ax < 3u) n[ax] = SSV_D(i, int(ax)) > 0.0 ? -1.0 : 1.0;
    else n[2] = 1.0;
    len = 1.0;
  }
  for (int a = 0; a < 3; ++a) n[a] = n[a] / len;
  /* Face the camera. */
  float facing = n[0] * SSV_D(i, 0) + n[1] * SSV_D(i, 1) + n[2] * SSV_D(i, 2);
  if (facing > 0.0)
    for (int a = 0; a < 3; ++a) n[a] = -n[a];
  float ld[3];
  ld[0] = l0 - p[0];
  ld[1] = l1 - p[1];
  ld[2] = l2 - p[2];
  float ll = sqrt(ld[0] * ld[0] + ld[1] * ld[1] + ld[2] * ld[2]);
  float diffuse = max(0.0, (n[0] * ld[0] + n[1] * ld[1] + n[2] * ld[2]) / max(ll, 1e-20));
  float vis = SSV_LIT(i) != 0u ? 1.0 : 0.0;
  /* Ambient plus the point light. The ambient part follows the angle to the camera (a
     dim headlight), so surfaces the light does not reach keep their shape instead of
     merging into one flat colour, as they would inside a building. */
  float dl = sqrt(SSV_D(i, 0) * SSV_D(i, 0) + SSV_D(i, 1) * SSV_D(i, 1) + SSV_D(i, 2) * SSV_D(i, 2));
  float view_cos = clamp(-(n[0] * SSV_D(i, 0) + n[1] * SSV_D(i, 1) + n[2] * SSV_D(i, 2)) / max(dl, 1e-20), 0.0, 1.0);
  float k = 0.10 + 0.16 * view_cos + 0.74 * diffuse * vis;
  return ssv_pack_rgb(k * 0.93, k * 0.88, k * 0.78);
}

/* The shadow ray of a primary hit: from just outside the entry face of the hit voxel
   towards the light, reaching it at t = 1. No shadow ray when the origin was inside a
   voxel (axis 3): such pixels count as lit. */
SSV_TFUNC SsvRay ssv_shadow_ray(SsvRay r, float t, uint axis, float l0, float l1, float l2) {
  SSV_PRECISE float p0 = r.ox + t * r.dx;
  SSV_PRECISE float p1 = r.oy + t * r.dy;
  SSV_PRECISE float p2 = r.oz + t * r.dz;
  if (axis == 0u) p0 += r.dx > 0.0 ? -0.01f : 0.01f;
  if (axis == 1u) p1 += r.dy > 0.0 ? -0.01f : 0.01f;
  if (axis == 2u) p2 += r.dz > 0.0 ? -0.01f : 0.01f;
  SsvRay s;
  s.ox = p0;
  s.oy = p1;
  s.oz = p2;
  s.dx = l0 - p0;
  s.dy = l1 - p1;
  s.dz = l2 - p2;
  s.ix = 1.0f / s.dx;
  s.iy = 1.0f / s.dy;
  s.iz = 1.0f / s.dz;
  s.tmax = 1.0f;
  return s;
}
