// Binary checkpoints of the SPH solver: everything the next step reads that
// setup() does not rebuild from the case, so that save at step n, load into
// a freshly set-up solver of the same case and continue gives bitwise the
// results of the uninterrupted run (tests/sph/test_sph_restart.cc).
//
// Layout (native byte order, as FESolver::save): a header (magic, format
// version, dim, neighbour mode, particle spacing, smoothing length,
// n_particles, n_pairs, n_candidates, n_broken), then every array as
// (uint64 count, raw elements) in a fixed order, then the scalars, then an
// end marker. Each array's count is checked on load against the header.

#include <hybeam/core/binary_io.h>
#include <hybeam/core/exceptions.h>
#include <hybeam/sph/sph_solver.h>

#include <cstring>
#include <istream>
#include <limits>
#include <ostream>
#include <type_traits>

namespace hybeam
{
  namespace
  {
    constexpr char          magic[8]       = {'H', 'Y', 'B', 'S', 'P', 'H', 'C', 'K'};
    constexpr std::uint32_t format_version = 3; // 3: broken-spring cause, fragments
    constexpr std::uint64_t end_marker     = 0x454e44534b504843ull; // "CHPKSDNE"

    const char *const truncated =
      "sph checkpoint: the file is truncated or was written by another version of HyBeam.";

  } // namespace

  static_assert(std::is_trivially_copyable<MaterialPointState>::value,
                "checkpoints copy material states as bytes");

  template <int dim>
  void
  SPHSolver<dim>::save(std::ostream &out) const
  {
    using binary::put;
    using binary::put_vector;
    const std::size_t N = n_particles();
    out.write(magic, sizeof(magic));
    put(out, format_version);
    put(out, static_cast<std::uint32_t>(dim));
    put(out, static_cast<std::uint32_t>(params.neighbours));
    put(out, params.dx);
    put(out, h);
    put(out, static_cast<std::uint64_t>(N));
    put(out, static_cast<std::uint64_t>(pair_i.size()));
    put(out, static_cast<std::uint64_t>(cand_i.size()));
    put(out, static_cast<std::uint64_t>(broken.size()));

    // Particles.
    for (const auto *a : {&x, &v, &f_total, &xsph_dv})
      put_vector(out, *a);
    put_vector(out, x_at_build);
    for (const auto *a : {&rho, &rho_next, &c, &damage, &psize, &hg_scale})
      put_vector(out, *a);
    for (const auto *a : {&kinds, &is_prescribed, &is_face})
      put_vector(out, *a);
    put_vector(out, states);
    put_vector(out, Pst);
    put_vector(out, Fdef);
    put_vector(out, R);
    put_vector(out, broken_count);

    // Pairs and incidence.
    for (const auto *a : {&pair_i, &pair_j, &pair_slot_i, &pair_slot_j})
      put_vector(out, *a);
    for (const auto *a :
         {&pair_f, &pair_damage, &pair_F, &pair_W, &pair_F0, &pair_W0, &pair_hg, &pair_rbreak})
      put_vector(out, *a);
    put_vector(out, pair_X0);
    put_vector(out, pair_force);
    put_vector(out, pair_changed);
    put_vector(out, inc_offset);
    put_vector(out, inc_entry);
    put_vector(out, inc_w);
    put_vector(out, inc_t);

    // Contact candidates.
    for (const auto *a : {&cand_i, &cand_j, &cand_offset, &cand_entry})
      put_vector(out, *a);
    put_vector(out, cand_force);

    // Broken springs and bookkeeping.
    put_vector(out, broken);
    for (const double d :
         {first_break, current_time, viscous_work, hourglass_work_total, eroded_energy,
          eroded_plastic, external_work, contact_potential, slave_work})
      put(out, d);
    put(out, n_lost);
    put_vector(out, fragments);
    put(out, n_rebuilds);
    put(out, static_cast<unsigned char>(forces_computed));
    put(out, static_cast<unsigned char>(all_reference_dirty));
    binary::put_string(out, fault_message);
    put(out, end_marker);
    AssertThrow(out, dealii::ExcMessage("sph checkpoint: writing failed (disk full?)"));
  }

  template <int dim>
  void
  SPHSolver<dim>::load(std::istream &in)
  {
    binary::Reader r(in, "sph checkpoint");
    char           m_read[sizeof(magic)] = {};
    in.read(m_read, sizeof(m_read));
    HYBEAM_CHECK_INPUT(in && std::memcmp(m_read, magic, sizeof(magic)) == 0,
                       "sph checkpoint: the data does not start with an SPH checkpoint header.");
    const auto version = r.value<std::uint32_t>();
    HYBEAM_CHECK_INPUT(version == format_version, "sph checkpoint: format version ", version,
                       ", this HyBeam reads version ", format_version, ".");
    const auto d = r.value<std::uint32_t>();
    HYBEAM_CHECK_INPUT(d == dim, "sph checkpoint is of a ", d, "D model, this case is ", dim, "D.");
    const auto nb_mode = r.value<std::uint32_t>();
    HYBEAM_CHECK_INPUT(nb_mode == static_cast<std::uint32_t>(params.neighbours),
                       "sph checkpoint was written with another sph/neighbours setting than this "
                       "case's.");
    const auto dx_read = r.value<double>();
    const auto h_read  = r.value<double>();
    HYBEAM_CHECK_INPUT(dx_read == params.dx && h_read == h, "sph checkpoint has particle spacing ",
                       dx_read, " m and smoothing length ", h_read, " m, this case has ", params.dx,
                       " m and ", h, " m.");
    const std::size_t N  = n_particles();
    const auto        nf = r.value<std::uint64_t>();
    HYBEAM_CHECK_INPUT(nf == N, "sph checkpoint has ", nf, " particles, this case has ", N,
                       " (another case, or other SPH windows?).");
    const auto P = r.value<std::uint64_t>();
    // The spring network is fixed by the case; a full-support pair list
    // follows the particles and is taken from the checkpoint.
    HYBEAM_CHECK_INPUT(params.neighbours != Neighbours::pseudo_spring || P == pair_i.size(),
                       "sph checkpoint has ", P, " springs, this case has ", pair_i.size(), ".");
    const auto          n_cand    = r.value<std::uint64_t>();
    const auto          n_broken  = r.value<std::uint64_t>();
    const std::uint64_t max_pairs = std::uint64_t(N) * (N - 1) / 2;
    HYBEAM_CHECK_INPUT(P <= max_pairs && n_cand <= max_pairs && n_broken <= P, truncated);

    // Particles.
    for (auto *a : {&x, &v, &f_total, &xsph_dv})
      r.vector(*a, N, "particle vectors");
    r.vector(x_at_build, N, "positions at the last rebuild", true);
    for (auto *a : {&rho, &rho_next, &c, &damage, &psize, &hg_scale})
      r.vector(*a, N, "particle scalars");
    for (auto *a : {&kinds, &is_prescribed, &is_face})
      r.vector(*a, N, "particle flags");
    r.vector(states, N, "material states");
    r.vector(Pst, N, "stress terms");
    r.vector(Fdef, N, "deformation gradients");
    r.vector(R, N, "artificial stresses");
    r.vector(broken_count, N, "broken spring counts");

    // Pairs and incidence.
    for (auto *a : {&pair_i, &pair_j, &pair_slot_i, &pair_slot_j})
      r.vector(*a, P, "pair indices");
    for (auto *a :
         {&pair_f, &pair_damage, &pair_F, &pair_W, &pair_F0, &pair_W0, &pair_hg, &pair_rbreak})
      r.vector(*a, P, "pair scalars");
    r.vector(pair_X0, P, "pair reference vectors");
    r.vector(pair_force, P, "pair forces");
    r.vector(pair_changed, P, "pair change flags");
    r.vector(inc_offset, N + 1, "incidence offsets");
    r.vector(inc_entry, 2 * P, "incidence entries");
    build_partners();
    r.vector(inc_w, 2 * P, "gradient weights");
    r.vector(inc_t, 2 * P, "reference weights");

    // Contact candidates.
    for (auto *a : {&cand_i, &cand_j})
      r.vector(*a, n_cand, "contact candidates");
    r.vector(cand_offset, N + 1, "contact candidate offsets");
    r.vector(cand_entry, 2 * n_cand, "contact candidate entries");
    r.vector(cand_force, n_cand, "contact candidate forces");

    // Broken springs and bookkeeping.
    r.vector(broken, n_broken, "broken springs");
    for (double *s :
         {&first_break, &current_time, &viscous_work, &hourglass_work_total, &eroded_energy,
          &eroded_plastic, &external_work, &contact_potential, &slave_work})
      r.value(*s);
    r.value(n_lost);
    r.vector(fragments, "retired fragments", N);
    r.value(n_rebuilds);
    forces_computed     = r.value<unsigned char>() != 0;
    all_reference_dirty = r.value<unsigned char>() != 0;
    r.string(fault_message);
    HYBEAM_CHECK_INPUT(r.value<std::uint64_t>() == end_marker, truncated);

    // Indices must point into the arrays (a damaged file must not crash).
    bool ok = inc_offset.back() == 2 * P && cand_offset.back() == 2 * n_cand;
    for (std::size_t k = 0; ok && k < P; ++k)
      ok = pair_i[k] < N && pair_j[k] < N && pair_slot_i[k] < 2 * P && pair_slot_j[k] < 2 * P;
    for (std::size_t k = 0; ok && k < n_cand; ++k)
      ok = cand_i[k] < N && cand_j[k] < N;
    for (std::size_t k = 0; ok && k < n_broken; ++k)
      ok = broken[k].i < N && broken[k].j < N;
    for (std::size_t i = 0; ok && i < N; ++i)
      ok = kinds[i] <= static_cast<unsigned char>(Kind::slave) &&
           inc_offset[i] <= inc_offset[i + 1] && cand_offset[i] <= cand_offset[i + 1];
    HYBEAM_CHECK_INPUT(ok, "sph checkpoint: inconsistent pair or candidate lists. ", truncated);
  }

  template void
  SPHSolver<2>::save(std::ostream &) const;
  template void
  SPHSolver<2>::load(std::istream &);
  template void
  SPHSolver<3>::save(std::ostream &) const;
  template void
  SPHSolver<3>::load(std::istream &);
} // namespace hybeam
