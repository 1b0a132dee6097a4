/* The beam pass for primary rays, valid C++ and GLSL 4.50 (shared by both renderers).

   Primary rays of a pinhole camera leave one eye, and at equal ray parameter t the rays
   of a tile of pixels lie in the rectangle spanned by its corner rays. So one ray per
   tile, through the tile's centre, can bound where every ray of the tile may first hit:
   the tile's rays are within w(t) = t * delta of the centre ray (L-inf, grid units; delta
   from the tile's corners). The pass walks the centre ray over a pyramid of coarse grids,
   level k of 2^k cells per axis of side s_k voxels, each dilated by one cell (a cell is
   marked when it or one of its 26 neighbours holds a voxel) and extended by one cell
   beyond the grid on every side. Level k may be used while w(t) <= s_k / 2, i.e. up to its
   cap t <= c_k = s_k / (2 delta) (c_k doubles per coarser level). While the centre ray
   stays in an unmarked cell of a usable level, no ray of the tile is within s_k / 2 of a
   voxel, so none hits one: the walk skips that cell. In a marked cell it goes to the
   finer level when that level is usable at t, and stops when none is (or at the finest
   level): that time, less two voxels of margin for rounding, starts every ray of the
   tile (ssv_trace_from). A skip that would pass the level's cap stops at the cap and goes
   on one level coarser; a step into an unmarked parent cell goes on one level coarser
   too, so empty space is crossed in cells as large as the pyramid's coarsest. The voxel a tile ray
   hits lies at least s_k / 2 inside the marked cells around it, which keeps the walk's own
   rounding (far below a voxel) from ever mattering. The renderers walk tiles of 8x8
   pixels, then their 4x4 sub-tiles from their tile's start (camera.h, beam_rays), whose
   smaller spread reaches finer levels.

   The includer binds SSV_BEAM_OCC(i): word i of the marked-cell bitmaps of levels kmin to
   kmax, one after the other, each starting on a word (ssv_beam_words); in level k, cell
   (x, y, z) in 0 .. 2^k + 1 (cell c spans voxels [(c - 1) s_k, c s_k)) is bit
   (z (2^k + 2) + y) (2^k + 2) + x. The tile ray carries its cap at level kmax in tmax. */

#define SSV_BEAM_MAX_LEVELS 11

/* Words of level k's bitmap (k <= 10: (2^k + 2)^3 fits 32 bits). */
SSV_TFUNC uint ssv_beam_words(uint k) {
  uint e = (1u << k) + 2u;
  return (e * e * e + 31u) >> 5u;
}

SSV_TFUNC uint ssv_beam_marked(uint base, uint k, int x, int y, int z) {
  uint e = (1u << k) + 2u;
  uint i = (uint(z) * e + uint(y)) * e + uint(x);
  return (SSV_BEAM_OCC(base + (i >> 5u)) >> (i & 31u)) & 1u;
}

/* Two voxels along the ray's major axis, in t: what a start time keeps before the first
   voxel it may hit, for the rounding of the times it came from (the beam's cell walk here,
   the C++ splat pass's box entries). */
SSV_TFUNC float ssv_start_margin(SsvRay r) {
  return 2.0 * min(abs(r.ix), min(abs(r.iy), abs(r.iz)));
}

/* A time before which no ray of the tile hits a voxel: its start time. side_max: s_kmax;
   t0: a time before which its rays are already known to hit nothing (the start of the
   tile a sub-tile lies in: its rays are some of that tile's), or 0. */
SSV_TFUNC float ssv_beam(SsvRay r, uint kmin, uint kmax, float side_max, float t0) {
  uint base[SSV_BEAM_MAX_LEVELS];
  uint words = 0u;
  for (uint k = kmin; k <= kmax; ++k) {
    base[k] = words;
    words += ssv_beam_words(k);
  }
  float o[3];
  float d[3];
  float inv[3];
  o[0] = r.ox; o[1] = r.oy; o[2] = r.oz;
  d[0] = r.dx; d[1] = r.dy; d[2] = r.dz;
  inv[0] = r.ix; inv[1] = r.iy; inv[2] = r.iz;
  float margin = ssv_start_margin(r);
  /* Powers of two: exact. */
  float up = float(1u << (kmax - kmin));
  uint k = kmin;
  float side = side_max * up;
  float inv_side = 1.0 / side;
  float cap = r.tmax * up;
  float lo = -side;
  float hi = float((1u << kmin) + 1u) * side;
  float tin = t0;
  float tout = cap;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < lo || o[a] >= hi) return max(0.0, tout - margin);
    } else {
      SSV_PRECISE float ta = (lo - o[a]) * inv[a];
      SSV_PRECISE float tb = (hi - o[a]) * inv[a];
      tin = max(tin, min(ta, tb));
      tout = min(tout, max(ta, tb));
    }
  }
  if (!(tin < tout)) return max(0.0, tout - margin);
  int cell[3];
  int step[3];
  int last = int(1u << kmin) + 1;
  for (int a = 0; a < 3; ++a) {
    SSV_PRECISE float p = o[a] + tin * d[a];
    SSV_PRECISE float c = p * inv_side + 1.0;
    /* Clamped first, so the truncation of a value >= 0 is its floor. */
    cell[a] = int(clamp(c, 0.0, float(last)));
    step[a] = d[a] > 0.0 ? 1 : (d[a] < 0.0 ? -1 : 0);
  }
  float t = tin;
  /* Every iteration crosses a cell face of some level or changes level; were the bound
     ever reached, the time reached is still a safe start. */
  uint bound = 8u * ((1u << kmax) + 2u) * (kmax - kmin + 1u) + 16u;
  for (uint n = 0u; n < bound; ++n) {
    if (ssv_beam_marked(base[k], k, cell[0], cell[1], cell[2]) != 0u) {
      if (k == kmax || !(t < 0.5 * cap)) return max(0.0, t - margin);
      /* The finer level, in this cell's children, by the position at t. */
      k = k + 1u;
      side = 0.5 * side;
      inv_side = 2.0 * inv_side;
      cap = 0.5 * cap;
      last = int(1u << k) + 1;
      for (int a = 0; a < 3; ++a) {
        SSV_PRECISE float p = o[a] + t * d[a];
        SSV_PRECISE float c = p * inv_side + 1.0;
        /* Children 2c - 1 and 2c (the padding cells have one child in the grid). */
        int first = max(0, 2 * cell[a] - 1);
        int second = min(last, 2 * cell[a]);
        cell[a] = int(clamp(c, float(first), float(second)));
      }
      continue;
    }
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
    bool coarser = false;
    bool cross = false;
    bool gone = false;
    if (!(tn < tout)) return max(0.0, tout - margin);
    if (tn > cap) {
      /* Past the cap this level's cells no longer bound the tile: one level coarser. */
      t = max(t, cap);
      coarser = true;
    } else {
      t = max(t, tn);
      for (int a = 0; a < 3; ++a) {
        if (tp[a] == tn) {
          int c = cell[a] + step[a];
          if (c < 0 || c > last) gone = true;
          if (((c - 1) >> 1) != ((cell[a] - 1) >> 1)) cross = true;
          cell[a] = c;
        }
      }
      /* Out of this level's cells: past its padding, moving away from the grid. At the
         coarsest level the ray has left; at a finer one it is in the coarser level's
         padding cell, which is marked (it was refined): a stop, like any marked cell the
         walk cannot refine. */
      if (gone) return max(0.0, (k == kmin ? tout : t) - margin);
      /* Into an unmarked parent cell: on one level coarser, which skips it whole. */
      if (cross && k > kmin &&
          ssv_beam_marked(base[k - 1u], k - 1u, ((cell[0] - 1) >> 1) + 1, ((cell[1] - 1) >> 1) + 1, ((cell[2] - 1) >> 1) + 1) == 0u)
        coarser = true;
    }
    if (coarser && k > kmin) {
      k = k - 1u;
      side = 2.0 * side;
      inv_side = 0.5 * inv_side;
      cap = 2.0 * cap;
      last = int(1u << k) + 1;
      for (int a = 0; a < 3; ++a) cell[a] = ((cell[a] - 1) >> 1) + 1;
    }
  }
  return max(0.0, t - margin);
}
