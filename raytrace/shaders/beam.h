/* The beam pass for primary rays, valid C++ and GLSL 4.50 (shared by both renderers).

   Primary rays of a pinhole camera leave one eye, and at equal ray parameter t the rays
   of a tile of pixels lie in the rectangle spanned by its corner rays. So one ray per
   tile, through the tile's centre, can bound where every ray of the tile may first hit:
   if the tile's rays are within w(t) = t * delta of the centre ray (L-inf, grid units;
   delta from the tile's corners) and a tile ray hits voxel X at time tx, then either
   w(tx) > side / 2, so tx > cap = side / (2 delta), or the centre ray at tx lies within
   side / 2 of X, inside the coarse cells next to X's. The pass walks the centre ray over a
   coarse grid of m^3 cells of `side` voxels, dilated by one cell (a cell is marked when
   it or one of its 26 neighbours holds a voxel), extended by one cell beyond the grid on
   every side, and stops at the first marked cell or at the cap: that time, less two
   voxels of margin for rounding, starts every ray of the tile (ssv_trace_from). The side
   / 2 slack keeps the walk's own rounding (far below a voxel) from ever mattering.

   The includer binds SSV_BEAM_OCC(i): word i of the marked-cell bitmap, cell (x, y, z)
   in 0 .. m + 1 (cell c spans voxels [(c - 1) side, c side)) at bit index
   (z (m + 2) + y) (m + 2) + x. The tile ray carries its cap in tmax. */

SSV_TFUNC uint ssv_beam_marked(uint m, int x, int y, int z) {
  uint e = m + 2u;
  uint i = (uint(z) * e + uint(y)) * e + uint(x);
  return (SSV_BEAM_OCC(i >> 5u) >> (i & 31u)) & 1u;
}

/* A time before which no ray of the tile hits a voxel: its start time. */
SSV_TFUNC float ssv_beam(SsvRay r, uint m, float side, float inv_side) {
  float o[3];
  float d[3];
  float inv[3];
  o[0] = r.ox; o[1] = r.oy; o[2] = r.oz;
  d[0] = r.dx; d[1] = r.dy; d[2] = r.dz;
  inv[0] = r.ix; inv[1] = r.iy; inv[2] = r.iz;
  /* Two voxels along the ray's major axis, in t. */
  float margin = 2.0 * min(abs(inv[0]), min(abs(inv[1]), abs(inv[2])));
  float lo = -side;
  float hi = float(m + 1u) * side;
  float tin = 0.0;
  float tout = r.tmax;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < lo || o[a] >= hi) return max(0.0, tout - margin);
    } else {
      SSV_PRECISE float t0 = (lo - o[a]) * inv[a];
      SSV_PRECISE float t1 = (hi - o[a]) * inv[a];
      tin = max(tin, min(t0, t1));
      tout = min(tout, max(t0, t1));
    }
  }
  if (!(tin < tout)) return max(0.0, tout - margin);
  int cell[3];
  int step[3];
  int last = int(m) + 1;
  for (int a = 0; a < 3; ++a) {
    SSV_PRECISE float p = o[a] + tin * d[a];
    SSV_PRECISE float c = p * inv_side + 1.0;
    /* Clamped first, so the truncation of a value >= 0 is its floor. */
    cell[a] = int(clamp(c, 0.0, float(last)));
    step[a] = d[a] > 0.0 ? 1 : (d[a] < 0.0 ? -1 : 0);
  }
  float t = tin;
  /* A walk crosses at most 3 (m + 2) cells; were the bound ever reached, the time reached
     is still a safe start. */
  uint bound = 3u * (m + 2u) + 3u;
  bool left = false;
  for (uint k = 0u; k < bound && !left; ++k) {
    if (ssv_beam_marked(m, cell[0], cell[1], cell[2]) != 0u) return max(0.0, min(t, tout) - margin);
    float tn = SSV_INF;
    float tp[3];
    for (int a = 0; a < 3; ++a) {
      tp[a] = SSV_INF;
      if (step[a] != 0) {
        /* The face the ray leaves cell c through: voxel c side (rising) or (c - 1) side. */
        float face = float(step[a] > 0 ? cell[a] : cell[a] - 1) * side;
        SSV_PRECISE float tf = (face - o[a]) * inv[a];
        tp[a] = tf;
        tn = min(tn, tf);
      }
    }
    if (!(tn < tout)) {
      left = true;
    } else {
      for (int a = 0; a < 3; ++a)
        if (tp[a] == tn) cell[a] = cell[a] + step[a];
      left = cell[0] < 0 || cell[1] < 0 || cell[2] < 0 || cell[0] > last || cell[1] > last || cell[2] > last;
      t = tn;
    }
  }
  return max(0.0, (left ? tout : t) - margin);
}
