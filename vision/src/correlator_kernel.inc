// The vectorised SAD correlator, written once against a small set of vector
// operations and included by correlator_simd.cpp inside one namespace per
// instruction set. Before inclusion the including namespace defines:
//
//   FTSIM_TARGET   the function attribute selecting the instruction set
//   Vec            a vector of kLanes int16 lanes; Mask its comparison result
//   loadWiden(p)   kLanes bytes from p as int16 lanes
//   load(p), store(p, v)       unaligned int16 loads and stores
//   add, sub, absDiff, vmin, vmax, vor, set1
//   less(a, b)     lanes where a < b;  select(m, a, b)  b where m, else a
//
// Lanes run along image columns: for one disparity the kernel updates the
// vertical sliding sums of a row, sums them horizontally over the window and
// compares the costs against the running left and right winners. The lanes
// past the band's end compute harmless garbage; they are excluded from the
// right winners (the only place they could leak into a real pixel).
//
// Deliberately no header includes: everything comes from the including file.

template <int kR>
FTSIM_TARGET void rowsImpl(const KernelArgs& a, int y0, int y1, RowSink& sink) {
  const int r = kR > 0 ? kR : a.r;
  const int dmin = a.dmin, dmax = a.dmax, nd = dmax - dmin + 1, nc = a.nc;
  const int nc_round = (nc + kLanes - 1) / kLanes * kLanes;
  const int wv_round = (nc_round + 2 * r + kLanes - 1) / kLanes * kLanes;
  const int nr_round = (nc_round + nd - 1 + kLanes - 1) / kLanes * kLanes;
  const int k_last = nc_round - kLanes;
  // Local copies: stores through the int16 buffers must not force reloads.
  const std::uint8_t* const left = a.left;
  const std::uint8_t* const right = a.right;
  const std::ptrdiff_t lstep = a.left_step, rstep = a.right_step;
  std::int16_t* const vbuf = a.v;
  std::int16_t* const cbuf = a.c;
  const std::ptrdiff_t vs = a.v_stride, cs = a.c_stride;
  std::int16_t* const lbest = a.lbest;
  std::int16_t* const ld = a.ld;
  std::int16_t* const rbest = a.rbest;
  std::int16_t* const rdis = a.rd;
  alignas(64) std::int16_t tail_bits[kLanes];
  for (int i = 0; i < kLanes; ++i) tail_bits[i] = k_last + i >= nc ? 0x7FFF : 0;
  const Vec tail = load(tail_bits);
  const Vec worst = set1(0x7FFF);
  const Vec first_d = set1(static_cast<std::int16_t>(dmin));

  for (int y = y0; y < y1; ++y) {
    for (int k = 0; k < nc_round; k += kLanes) {
      store(lbest + k, worst);
      store(ld + k, first_d);
    }
    for (int q = 0; q < nr_round; q += kLanes) {
      store(rbest + q, worst);
      store(rdis + q, first_d);
    }
    for (int d = dmin; d <= dmax; ++d) {
      std::int16_t* v = vbuf + (d - dmin) * vs;
      // Sums column j is image column dmax + j; the right image d further left.
      const std::uint8_t* lcol = left + dmax;
      const std::uint8_t* rcol = right + (dmax - d);
      if (y == y0) {
        for (int j = 0; j < wv_round; j += kLanes) {
          Vec s = sub(worst, worst);
          for (int yy = y - r; yy <= y + r; ++yy)
            s = add(s, absDiff(loadWiden(lcol + yy * lstep + j), loadWiden(rcol + yy * rstep + j)));
          store(v + j, s);
        }
      } else {
        const std::uint8_t* ln = lcol + (y + r) * lstep;
        const std::uint8_t* rn = rcol + (y + r) * rstep;
        const std::uint8_t* lo = lcol + (y - r - 1) * lstep;
        const std::uint8_t* ro = rcol + (y - r - 1) * rstep;
        for (int j = 0; j < wv_round; j += kLanes) {
          const Vec in = absDiff(loadWiden(ln + j), loadWiden(rn + j));
          const Vec out = absDiff(loadWiden(lo + j), loadWiden(ro + j));
          store(v + j, add(load(v + j), sub(in, out)));
        }
      }
      // Window sums = costs; left and right winners (ties keep the smaller
      // disparity, which comes first).
      std::int16_t* c = cbuf + (d - dmin) * cs;
      std::int16_t* rb = rbest + (dmax - d);
      std::int16_t* rd = rdis + (dmax - d);
      const Vec dv = set1(static_cast<std::int16_t>(d));
      for (int k = 0; k < nc_round; k += kLanes) {
        Vec cost = load(v + k);
        for (int t = 1; t <= 2 * r; ++t) cost = add(cost, load(v + k + t));
        const Vec lb = load(lbest + k);
        store(ld + k, select(less(cost, lb), load(ld + k), dv));
        store(lbest + k, vmin(cost, lb));
        store(c + k, cost);
        // Right winners: right pixel q = k + (dmax − d). Past the band's end
        // the costs become "worst" so that they never win a right pixel.
        if (k == k_last) cost = vmax(cost, tail);
        const Vec rbv = load(rb + k);
        store(rd + k, select(less(cost, rbv), load(rd + k), dv));
        store(rb + k, vmin(cost, rbv));
      }
    }
    if (a.uniqueness > 0) {
      // Ambiguous: some cost at least 2 px from the winner is below the
      // threshold. Thresholds need 32-bit products, so they are scalar.
      for (int k = 0; k < nc_round; ++k)
        a.threshold[k] = uniquenessThreshold(a.lbest[k], a.uniqueness);
      const Vec zero = sub(worst, worst);
      const Vec ones = set1(1);
      for (int k = 0; k < nc_round; k += kLanes) store(a.ambiguous + k, zero);
      for (int d = dmin; d <= dmax; ++d) {
        const std::int16_t* c = a.c + (d - dmin) * a.c_stride;
        const Vec below = set1(static_cast<std::int16_t>(d - 1));
        const Vec above = set1(static_cast<std::int16_t>(d + 1));
        for (int k = 0; k < nc_round; k += kLanes) {
          const Vec dl = load(a.ld + k);
          // far = 1 where dl < d − 1 or dl > d + 1
          const Vec far = select(less(above, dl), select(less(dl, below), zero, ones), ones);
          const Vec amb = load(a.ambiguous + k);
          store(a.ambiguous + k,
                select(less(load(c + k), load(a.threshold + k)), amb, vor(amb, far)));
        }
      }
    }
    sink.row(RowWinners{y, a.ld, a.lbest, a.c, a.c_stride, a.rd, a.rbest,
                        a.uniqueness > 0 ? a.ambiguous : nullptr});
  }
}

FTSIM_TARGET void rows(const KernelArgs& a, int y0, int y1, RowSink& sink) {
  switch (a.r) {
    case 1:
      return rowsImpl<1>(a, y0, y1, sink);
    case 2:
      return rowsImpl<2>(a, y0, y1, sink);
    case 3:
      return rowsImpl<3>(a, y0, y1, sink);
    case 4:
      return rowsImpl<4>(a, y0, y1, sink);
    case 5:
      return rowsImpl<5>(a, y0, y1, sink);
    case 6:
      return rowsImpl<6>(a, y0, y1, sink);
    case 7:
      return rowsImpl<7>(a, y0, y1, sink);
    default:
      return rowsImpl<0>(a, y0, y1, sink);
  }
}
