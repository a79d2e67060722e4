// The vectorised peak filter, left/right check, uniqueness, max-cost and
// subpixel of one row (the scalar reference is RowFilter::apply in
// correlator.cpp), included by correlator_simd.cpp for the levels with
// gathers (AVX2, AVX-512). Lanes are int32 (VecW, kLanesW per vector) and hold
// pixels k … k + kLanesW − 1 of the band. Before inclusion the namespace
// defines, besides the correlator's operations:
//
//   VecW, MaskW, kLanesW
//   loadW16(p)        kLanesW int16 from p, sign-extended
//   gatherW16(b, i)   b[i] per lane (int16, sign-extended); reads b[i + 1] too
//   addW subW mulW minW maxW absW set1W  shlW<n>  storeW(int32*, v)
//   eqW gtW  mOr mNot mAndNot(a, b) = a & ~b   selectW(m, a, b) = m ? b : a
//   iotaW()           0, 1, … kLanesW − 1
//   countW(m)         number of lanes set in m
//   storeW16(p, v), storeW8(p, v)   kLanesW lanes narrowed to int16 / uint8
//
// The subpixel rounding is the reference's exactly: q = round(|num| / den),
// halves up, found by a binary search over q ∈ [0, 8] with additions and
// comparisons only (|num| ≤ 8·den because the winner is a minimum).

// One step of the rounding search: take q + s when 2|num| ≥ (2(q + s) − 1)·den.
FTSIM_OP void roundingStep(VecW& base, VecW& q, VecW add_den, VecW two_an, std::int32_t s) {
  const VecW cand = addW(base, add_den);
  const MaskW take = mNot(gtW(cand, two_an));
  base = selectW(take, base, cand);
  q = selectW(take, q, addW(q, set1W(s)));
}

FTSIM_OP VecW statusW(DisparityStatus s) { return set1W(static_cast<std::int32_t>(s)); }

FTSIM_TARGET void filterRowImpl(const RowWinners& w, const RowFilter& f, std::int16_t* disp_tmp,
                                std::uint8_t* status_tmp, StatusCounts& counts) {
  const int dmin = f.dmin, dmax = f.dmax;
  const DisparityFilterOptions& o = f.options;
  const VecW v_dmin = set1W(dmin), v_dmax = set1W(dmax);
  const VecW v_lo = set1W(dmin + 1), v_hi = set1W(dmax - 1);
  const VecW v_stride = set1W(static_cast<std::int32_t>(w.cost_stride));
  const VecW v_two_stride = set1W(static_cast<std::int32_t>(2 * w.cost_stride));
  const VecW v_base_below = set1W(-(dmin + 1));  // dl − 1 − dmin
  const VecW v_tol = set1W(o.lr_tolerance);
  const VecW v_max_cost = set1W(o.max_cost);
  const VecW zero = set1W(0);
  const VecW v_invalid = set1W(kInvalidDisparity);
  const VecW s_valid = statusW(DisparityStatus::kValid);
  const VecW s_end = statusW(DisparityStatus::kRangeEnd);
  const VecW s_lr = statusW(DisparityStatus::kLeftRight);
  const VecW s_flat = statusW(DisparityStatus::kFlat);
  const VecW s_amb = statusW(DisparityStatus::kAmbiguous);
  const VecW s_high = statusW(DisparityStatus::kHighCost);
  const VecW iota = iotaW();
  const VecW v_nc = set1W(f.nc);
  std::int64_t n_valid = 0, n_end = 0, n_lr = 0, n_flat = 0, n_amb = 0, n_high = 0;
  for (int k = 0; k < f.nc; k += kLanesW) {
    const VecW kv = addW(set1W(k), iota);
    const VecW dl = loadW16(w.left_d + k);
    const VecW at = loadW16(w.left_cost + k);
    const MaskW at_end = mOr(eqW(dl, v_dmin), eqW(dl, v_dmax));
    // Costs next to the winner (clamped into the range at its ends, unused there).
    const VecW dlc = maxW(minW(dl, v_hi), v_lo);
    const VecW ib = addW(mulW(addW(dlc, v_base_below), v_stride), kv);
    const VecW below = gatherW16(w.costs, ib);
    const VecW above = gatherW16(w.costs, addW(ib, v_two_stride));
    const VecW dr = gatherW16(w.right_d, subW(addW(kv, v_dmax), dl));

    VecW status = s_valid;
    if (o.max_cost > 0) status = selectW(gtW(at, v_max_cost), status, s_high);
    if (w.ambiguous) status = selectW(mNot(eqW(loadW16(w.ambiguous + k), zero)), status, s_amb);
    if (o.peak_filter) {
      const MaskW flat = mAndNot(mOr(eqW(below, at), eqW(above, at)), at_end);
      status = selectW(flat, status, s_flat);
    }
    if (o.lr_check) status = selectW(gtW(absW(subW(dl, dr)), v_tol), status, s_lr);
    if (o.peak_filter) status = selectW(at_end, status, s_end);

    // Subpixel offset [1/16 px] where the winner has a strict neighbourhood.
    const VecW num = shlW<kDisparityFracBits>(subW(below, above));
    const VecW den = shlW<1>(subW(addW(below, above), shlW<1>(at)));
    const MaskW use = mAndNot(gtW(den, zero), at_end);
    const VecW two_an = shlW<1>(absW(num));
    VecW base = subW(zero, den);  // (2q − 1)·den for q = 0
    VecW q = zero;
    roundingStep(base, q, shlW<3>(den), two_an, 4);
    roundingStep(base, q, shlW<2>(den), two_an, 2);
    roundingStep(base, q, shlW<1>(den), two_an, 1);
    roundingStep(base, q, shlW<1>(den), two_an, 1);  // q = 8 only from q = 7
    VecW offset = selectW(gtW(zero, num), q, subW(zero, q));
    offset = selectW(use, zero, offset);
    const VecW disp = addW(shlW<kDisparityFracBits>(dl), offset);
    storeW16(disp_tmp + k, selectW(eqW(status, s_valid), v_invalid, disp));
    storeW8(status_tmp + k, status);
    const MaskW in_band = gtW(v_nc, kv);
    n_valid += countW(mAndNot(eqW(status, s_valid), mNot(in_band)));
    n_end += countW(mAndNot(eqW(status, s_end), mNot(in_band)));
    n_lr += countW(mAndNot(eqW(status, s_lr), mNot(in_band)));
    n_flat += countW(mAndNot(eqW(status, s_flat), mNot(in_band)));
    n_amb += countW(mAndNot(eqW(status, s_amb), mNot(in_band)));
    n_high += countW(mAndNot(eqW(status, s_high), mNot(in_band)));
  }
  counts[static_cast<int>(DisparityStatus::kValid)] += n_valid;
  counts[static_cast<int>(DisparityStatus::kRangeEnd)] += n_end;
  counts[static_cast<int>(DisparityStatus::kLeftRight)] += n_lr;
  counts[static_cast<int>(DisparityStatus::kFlat)] += n_flat;
  counts[static_cast<int>(DisparityStatus::kAmbiguous)] += n_amb;
  counts[static_cast<int>(DisparityStatus::kHighCost)] += n_high;
}

FTSIM_TARGET void filterRow(const RowWinners& w, const RowFilter& f, std::int16_t* disparity,
                            std::uint8_t* status, StatusCounts& counts, unsigned char* scratch) {
  // Whole vectors go to scratch, then exactly the band's columns to the row.
  auto* disp_tmp = reinterpret_cast<std::int16_t*>(scratch);
  std::uint8_t* status_tmp = scratch + 2 * (f.nc + kLanesW);
  filterRowImpl(w, f, disp_tmp, status_tmp, counts);
  std::memcpy(disparity + f.x_begin, disp_tmp, f.nc * sizeof(std::int16_t));
  std::memcpy(status + f.x_begin, status_tmp, f.nc);
}
