// Pseudo-spring SPH (formulas and choices in docs/theory_sph.md): lattice, spring network, rates, damage on springs,
// contact, time stepping. Deterministic threading: see thread_pool.h.

#include <deal.II/base/symmetric_tensor.h>

#include <hybeam/core/exceptions.h>
#include <hybeam/sph/sph_solver.h>

// GCC 12 warns about `__m512d __Y = __Y;` in its own AVX-512 intrinsics
// headers when Eigen's packet code is inlined (-march=native on an AVX-512
// machine); a false positive in system headers, silenced for this include.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Dense>
#pragma GCC diagnostic pop

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <numeric>

namespace hybeam
{
  using dealii::Point;
  using dealii::SymmetricTensor;
  using dealii::Tensor;

  namespace
  {
    constexpr std::uint32_t second_bit = 0x80000000u;
    constexpr std::uint32_t index_mask = 0x7fffffffu;
    // Reductions add per-block partial sums in block order (thread-count
    // independent). 256 particles a block lets a hybrid window of ~1000
    // particles use two threads in the particle loops.
    constexpr std::size_t block_size = 256;
    // Fewest items a thread gets in the cheap loops (kicks, drift, time
    // step, energies, kernel values, contact candidates, patch power): below
    // that, starting and joining the threads costs more than it saves.
    constexpr std::size_t cheap_per_thread = 1024;

    // ---------------------------------------------------------------
    // Correction matrix C = B^-1 (pseudo-inverse when near singular).
    // B = sum f V_j grad W (x) (x_j - x_i) is symmetric positive
    // semi-definite because grad_i W_ij is parallel to x_i - x_j.

    inline Tensor<2, 2>
    correction_matrix(const Tensor<2, 2> &B, const double threshold)
    {
      Tensor<2, 2> C;
      const double a  = B[0][0];
      const double b  = 0.5 * (B[0][1] + B[1][0]);
      const double d  = B[1][1];
      const double mm = 0.5 * (a + d);
      const double r2 = 0.25 * (a - d) * (a - d) + b * b;
      // Well conditioned (l2 > threshold l1 > 0, l1,2 = mm -+ r) without the
      // square root: mm (1 - threshold) > r (1 + threshold) with mm > 0.
      const double u = mm * (1. - threshold), w = 1. + threshold;
      const auto   inverse = [&]() {
        const double s = 1. / (a * d - b * b);
        C[0][0]        = s * d;
        C[1][1]        = s * a;
        C[0][1] = C[1][0] = -s * b;
        return C;
      };
      if (mm > 0. && threshold >= 0. && threshold < 1. && u * u > r2 * w * w)
        return inverse();
      const double r  = std::sqrt(r2);
      const double l1 = mm + r, l2 = mm - r;
      if (!(l1 > 0.))
        return C;
      if (l2 > threshold * l1)
        return inverse();
      // Rank one: keep the direction of the largest eigenvalue.
      double n0 = b, n1 = l1 - a;
      if (n0 * n0 + n1 * n1 < (l1 - d) * (l1 - d) + b * b)
        n0 = l1 - d, n1 = b;
      const double nn = n0 * n0 + n1 * n1;
      if (!(nn > 0.))
        {
          // Diagonal B: the largest diagonal entry.
          if (a >= d)
            C[0][0] = 1. / a;
          else
            C[1][1] = 1. / d;
          return C;
        }
      const double s = 1. / (l1 * nn);
      C[0][0]        = s * n0 * n0;
      C[1][1]        = s * n1 * n1;
      C[0][1] = C[1][0] = s * n0 * n1;
      return C;
    }

    inline Tensor<2, 3>
    correction_matrix(const Tensor<2, 3> &B, const double threshold)
    {
      SymmetricTensor<2, 3> S;
      for (unsigned int a = 0; a < 3; ++a)
        for (unsigned int b = a; b < 3; ++b)
          S[a][b] = 0.5 * (B[a][b] + B[b][a]);
      // Eigenvalues of a symmetric 3x3 (trigonometric method).
      const double p1 = S[0][1] * S[0][1] + S[0][2] * S[0][2] + S[1][2] * S[1][2];
      const double q  = dealii::trace(S) / 3.;
      const double p2 = (S[0][0] - q) * (S[0][0] - q) + (S[1][1] - q) * (S[1][1] - q) +
                        (S[2][2] - q) * (S[2][2] - q) + 2. * p1;
      const double p = std::sqrt(p2 / 6.);
      double       lmax, lmin;
      if (p <= 1e-14 * std::abs(q))
        lmax = lmin = q;
      else
        {
          const SymmetricTensor<2, 3> Bn  = (1. / p) * (S - q * dealii::unit_symmetric_tensor<3>());
          const double                rr  = std::clamp(0.5 * dealii::determinant(Bn), -1., 1.);
          const double                phi = std::acos(rr) / 3.;
          lmax                            = q + 2. * p * std::cos(phi);
          lmin                            = q + 2. * p * std::cos(phi + 2. * M_PI / 3.);
        }
      Tensor<2, 3> C;
      if (!(lmax > 0.))
        return C;
      if (lmin > threshold * lmax)
        {
          const SymmetricTensor<2, 3> Si = dealii::invert(S);
          for (unsigned int a = 0; a < 3; ++a)
            for (unsigned int b = 0; b < 3; ++b)
              C[a][b] = Si[a][b];
          return C;
        }
      const auto eig = dealii::eigenvectors(S);
      for (const auto &e : eig)
        if (e.first > threshold * lmax)
          for (unsigned int a = 0; a < 3; ++a)
            for (unsigned int b = 0; b < 3; ++b)
              C[a][b] += e.second[a] * e.second[b] / e.first;
      return C;
    }

    // Artificial stress (Gray, Monaghan & Swift 2001): R = sum over
    // principal directions of -eps sigma_a n_a n_a for tensile sigma_a.
    inline SymmetricTensor<2, 2>
    artificial_stress(const Tensor<2, 2> &s, const double eps)
    {
      const double          a = s[0][0], b = s[0][1], d = s[1][1];
      const double          mm = 0.5 * (a + d), r = std::sqrt(0.25 * (a - d) * (a - d) + b * b);
      const double          l1 = mm + r, l2 = mm - r;
      SymmetricTensor<2, 2> R;
      if (l1 <= 0.)
        return R;
      const double theta = 0.5 * std::atan2(2. * b, a - d);
      const double cs = std::cos(theta), sn = std::sin(theta);
      const double r1 = l1 > 0. ? -eps * l1 : 0.;
      const double r2 = l2 > 0. ? -eps * l2 : 0.;
      R[0][0]         = r1 * cs * cs + r2 * sn * sn;
      R[1][1]         = r1 * sn * sn + r2 * cs * cs;
      R[0][1]         = (r1 - r2) * cs * sn;
      return R;
    }

    inline SymmetricTensor<2, 3>
    artificial_stress(const Tensor<2, 3> &s, const double eps)
    {
      SymmetricTensor<2, 3> S, R;
      for (unsigned int a = 0; a < 3; ++a)
        for (unsigned int b = a; b < 3; ++b)
          S[a][b] = s[a][b];
      if (dealii::trace(S) <= 0. && dealii::second_invariant(S) >= 0. &&
          dealii::determinant(S) <= 0.)
        {
          // All principal stresses <= 0 (Descartes' rule on the characteristic
          // polynomial): nothing to do.
          return R;
        }
      for (const auto &e : dealii::eigenvectors(S))
        if (e.first > 0.)
          R -= (eps * e.first) * dealii::symmetrize(dealii::outer_product(e.second, e.second));
      return R;
    }

    /**
     * Weighted least-squares fit of a field around particle i with a
     * quadratic basis p(d) = [d/h, (d (x) d)/h^2 (upper triangle, diagonal
     * halved)]: M = sum_j w_j p_j p_j^T; the gradient weight of neighbour j
     * is w_j [M^-1 p_j]_(0..dim-1) / h, exact for quadratic fields.
     */
    template <int dim>
    struct QuadraticFit
    {
      static constexpr int n_basis          = dim == 2 ? 5 : 9;
      using Vec                             = Eigen::Matrix<double, n_basis, 1>;
      using Mat                             = Eigen::Matrix<double, n_basis, n_basis>;
      Mat                                 M = Mat::Zero();
      Eigen::LDLT<Mat>                    ldlt;
      Eigen::Matrix<double, dim, n_basis> G; // first dim rows of M^-1

      static Vec
      basis(const Tensor<1, dim> &d, const double h)
      {
        Vec          p;
        const double s = 1. / h;
        for (int a = 0; a < dim; ++a)
          p[a] = d[a] * s;
        if constexpr (dim == 2)
          {
            p[2] = 0.5 * p[0] * p[0];
            p[3] = p[0] * p[1];
            p[4] = 0.5 * p[1] * p[1];
          }
        else
          {
            p[3] = 0.5 * p[0] * p[0];
            p[4] = 0.5 * p[1] * p[1];
            p[5] = 0.5 * p[2] * p[2];
            p[6] = p[0] * p[1];
            p[7] = p[0] * p[2];
            p[8] = p[1] * p[2];
          }
        return p;
      }

      void
      add(const Tensor<1, dim> &d, const double weight, const double h)
      {
        const Vec p = basis(d, h);
        M.noalias() += weight * p * p.transpose();
      }

      bool
      factorize()
      {
        // Ridge on the quadratic coefficients only: a linear field keeps its
        // exact (zero-residual) fit, identifiable curvatures are fitted, and
        // a curvature the stencil cannot see (e.g. d2/dn2 on a one-sided
        // two-row face stencil) is set to zero instead of making M singular.
        double qmax = 0.;
        for (int a = dim; a < n_basis; ++a)
          qmax = std::max(qmax, M(a, a));
        for (int a = dim; a < n_basis; ++a)
          M(a, a) += 1e-4 * qmax;
        ldlt.compute(M);
        if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-10) || !ldlt.isPositive())
          return false;
        const Mat inv = ldlt.solve(Mat::Identity());
        G             = inv.template topRows<dim>();
        return G.allFinite();
      }

      Tensor<1, dim>
      weight(const Tensor<1, dim> &d, const double w, const double h) const
      {
        const Eigen::Matrix<double, dim, 1> g = G * basis(d, h);
        Tensor<1, dim>                      out;
        for (int a = 0; a < dim; ++a)
          out[a] = w * g[a] / h;
        return out;
      }
    };

    template <int dim>
    bool
    finite(const Tensor<1, dim> &t)
    {
      for (unsigned int d = 0; d < dim; ++d)
        if (!std::isfinite(t[d]))
          return false;
      return true;
    }

    template <int dim>
    std::string
    point_text(const Tensor<1, dim> &p)
    {
      std::string s = "(";
      for (unsigned int d = 0; d < dim; ++d)
        s += (d ? ", " : "") + internal::concat(p[d]);
      return s + ")";
    }

  } // namespace

  // =================================================================
  // Construction and setup
  // =================================================================

  template <int dim>
  SPHSolver<dim>::SPHSolver(const Parameters &parameters,
                            const Geometry   &geometry,
                            const Material   &material)
    : params(parameters)
    , geometry(geometry)
    , material(material)
    , team(parameters.threads)
  {
    HYBEAM_CHECK_INPUT(dim == 3 || material.stress_state() != StressState::three_dimensional,
                       "sph: a 2D model needs material stress state plane stress or plane strain.");
    HYBEAM_CHECK_INPUT(dim == 2 || material.stress_state() == StressState::three_dimensional,
                       "sph: a 3D model needs material stress state 3d.");
  }

  template <int dim>
  SPHSolver<dim>::~SPHSolver() = default;

  // The global lattice of setup(): n_d points per direction at the cell
  // centres, rows j_lo..j_hi-1 through the height (negative and beyond
  // n[1]: wall layers), and the particle number of each lattice point (-1
  // where empty).
  template <int dim>
  struct SPHSolver<dim>::Lattice
  {
    std::array<long, 3> n    = {{1, 1, 1}};
    long                j_lo = 0, j_hi = 0;
    std::vector<long>   grid;

    std::size_t
    index(const long i, const long j, const long k) const
    {
      return (std::size_t(i) * std::size_t(j_hi - j_lo) + std::size_t(j - j_lo)) * n[2] +
             std::size_t(k);
    }
    bool
    contains(const long i, const long j, const long k) const
    {
      return i >= 0 && i < n[0] && j >= j_lo && j < j_hi && k >= 0 && k < n[2];
    }
  };

  template <int dim>
  void
  SPHSolver<dim>::setup(const std::vector<std::array<double, 4>> &regions)
  {
    Lattice lattice = make_lattice();
    set_discretisation_constants();

    const bool hybrid = !regions.empty();
    const long walls  = hybrid ? 0 : long(params.wall_layers);
    const bool clamps = !hybrid && geometry.kind == Geometry::Kind::beam &&
                        (geometry.left_clamped() || geometry.right_clamped());
    lattice.j_lo = clamps ? -walls : 0;
    lattice.j_hi = clamps ? lattice.n[1] + walls : lattice.n[1];
    fill_lattice(regions, lattice);
    const double mass = rho0 * spacing[0] * spacing[1] * spacing[2];
    init_particle_fields(mass);

    pair_i.clear();
    pair_j.clear();
    if (params.neighbours == Neighbours::pseudo_spring)
      {
        build_spring_network(lattice);
        init_pair_arrays();
        build_incidence();
      }

    // Domain bounds for the fault check.
    const double x_lo = geometry.x_min(), x_hi = geometry.x_max();
    const double H = geometry.height(), B = geometry.breadth;
    double       margin = params.domain_margin;
    if (margin <= 0.)
      margin = params.domain_margin_factor * std::max({x_hi - x_lo, H, dim == 3 ? B : 0.});
    bounds[0] = x_lo - margin, bounds[1] = x_hi + margin;
    bounds[2] = -walls * spacing[1] - margin, bounds[3] = H + walls * spacing[1] + margin;
    bounds[4] = -margin, bounds[5] = B + margin;

    contact_k = params.contact_stiffness * mass * c_ref * c_ref / (params.dx * params.dx);
    reset_bookkeeping();
    // threads = 0 (all cores): a very small particle set runs on one
    // thread (below two blocks of the particle loops there is nothing to
    // split). A hybrid window of ~1000 particles gains from two: with the
    // FE and SPH sharing one pool (ThreadTeam) and blocks of 256,
    // cases/long_beam at L/H = 100 (928 particles) took 3.2-3.7 s on two
    // threads against 4.5-5.4 s on one (alternating runs, 2-core VM).
    // Before, on two separate pools with blocks of 1024, two threads were
    // slower (6.3 s against 5.1 s). Results do not depend on it.
    if (params.threads == 0 && x.size() < min_particles_per_extra_thread && team.n_threads() > 1)
      team = ThreadTeam(1);
    rebuild_neighbour_lists();
  }

  // Points per direction n_d = round(extent_d/dx) and the lattice spacings
  // (checked: at least two layers through the height, spacings within 10%
  // of each other).
  template <int dim>
  typename SPHSolver<dim>::Lattice
  SPHSolver<dim>::make_lattice()
  {
    const double dx     = params.dx;
    const double H      = geometry.height();
    const double B      = geometry.breadth;
    const double ext[3] = {geometry.x_max() - geometry.x_min(), H, B};

    Lattice lattice;
    auto   &n = lattice.n;
    for (unsigned int d = 0; d < dim; ++d)
      {
        n[d]       = std::max(1L, std::lround(ext[d] / dx));
        spacing[d] = ext[d] / n[d];
      }
    if (dim == 2)
      spacing[2] = B;
    HYBEAM_CHECK_INPUT(n[1] >= 2, "sph/particle spacing = ", dx,
                       " m leaves fewer than 2 particle layers "
                       "through the height ",
                       H, " m of the body; allowed: dx <= ", 0.5 * H, " m.");
    double s_min = spacing[0], s_max = spacing[0];
    for (unsigned int d = 1; d < dim; ++d)
      s_min = std::min(s_min, spacing[d]), s_max = std::max(s_max, spacing[d]);
    HYBEAM_CHECK_INPUT(s_max <= 1.1 * s_min, "sph/particle spacing = ", dx,
                       " m does not fit the body: the lattice "
                       "spacings ",
                       spacing[0], ", ", spacing[1], dim == 3 ? ", " : "",
                       dim == 3 ? internal::concat(spacing[2]) : std::string(),
                       " m differ by more than 10%. Choose dx so that it divides the length, "
                       "height",
                       dim == 3 ? " and breadth" : "", " of the body (nearly) exactly.");
    contact_distance = s_min;
    return lattice;
  }

  // Kernel, reference density and wave speed, and the hourglass projection
  // limit: 0.1 r, and at most the strain at which the hourglass stiffness
  // c_hg E reaches the initial yield stress (so the hourglass resistance of
  // a pair never exceeds the strength).
  template <int dim>
  void
  SPHSolver<dim>::set_discretisation_constants()
  {
    const double dx = params.dx;
    h               = params.h_over_dx * dx;
    kernel          = sph::Kernel(params.kernel, dim, h);
    rho0            = material.density();
    c_ref           = material.wave_speed();
    c_ratio_ref     = material.sound_speed(1.);
    w_dx            = kernel.value(dx);
    ks              = dim == 2 ? 1. / geometry.breadth : 1.;

    hg_limit        = 0.1;
    eps_yield       = std::numeric_limits<double>::infinity();
    const double sy = material.yield_stress(material.initial_state());
    if (std::isfinite(sy) && sy > 0.)
      {
        eps_yield = sy / material.youngs_modulus();
        if (params.hourglass_control > 0.)
          hg_limit =
            std::min(hg_limit, sy / (params.hourglass_control * material.youngs_modulus()));
      }
  }

  // The reference positions X, kinds and flags of the particles: every
  // lattice point inside the body (and the regions, when given), plus the
  // wall layers over the clamp lengths; lattice.grid numbers them.
  template <int dim>
  void
  SPHSolver<dim>::fill_lattice(const std::vector<std::array<double, 4>> &regions, Lattice &lattice)
  {
    const double dx     = params.dx;
    const double x_lo   = geometry.x_min();
    const bool   hybrid = !regions.empty();
    const auto  &n      = lattice.n;
    lattice.grid.assign(std::size_t(n[0]) * std::size_t(lattice.j_hi - lattice.j_lo) *
                          std::size_t(n[2]),
                        -1);
    auto coordinate = [&](long i, long j, long k) {
      Tensor<1, dim> p;
      p[0] = x_lo + (i + 0.5) * spacing[0];
      p[1] = (j + 0.5) * spacing[1];
      if constexpr (dim == 3)
        p[2] = (k + 0.5) * spacing[2];
      (void)k;
      return p;
    };
    auto in_regions = [&](const Tensor<1, dim> &p) {
      if (!hybrid)
        return true;
      const double tol = 1e-9 * dx;
      for (const auto &b : regions)
        if (p[0] >= b[0] - tol && p[0] <= b[1] + tol && p[1] >= b[2] - tol && p[1] <= b[3] + tol)
          return true;
      return false;
    };

    X.clear();
    kinds.clear();
    is_prescribed.clear();
    is_wall.clear();
    for (long i = 0; i < n[0]; ++i)
      for (long j = lattice.j_lo; j < lattice.j_hi; ++j)
        for (long k = 0; k < n[2]; ++k)
          {
            const Tensor<1, dim> p    = coordinate(i, j, k);
            const bool           wall = (j < 0 || j >= n[1]);
            if (wall)
              {
                if (!geometry.in_clamp_region(p[0]))
                  continue;
              }
            else if (!(dim == 3 ? geometry.inside(p[0], p[1], p[dim - 1]) :
                                  geometry.inside(p[0], p[1])) ||
                     !in_regions(p))
              continue;
            lattice.grid[lattice.index(i, j, k)] = long(X.size());
            X.push_back(p);
            kinds.push_back(static_cast<unsigned char>(wall ? Kind::fixed : Kind::free));
            is_wall.push_back(wall);
            is_prescribed.push_back(!wall && in_velocity_patch(p));
          }
    HYBEAM_CHECK_INPUT(!X.empty(), "sph: no particle inside the body",
                       hybrid ? " and the SPH windows" : "", " with sph/particle spacing = ", dx,
                       " m.");
  }

  // Whether a body particle at @p p carries the prescribed velocity: within
  // one lattice spacing of the patch's edge, between its ends.
  template <int dim>
  bool
  SPHSolver<dim>::in_velocity_patch(const Tensor<1, dim> &p) const
  {
    const auto &vp = geometry.velocity_patch;
    if (!vp.enabled)
      return false;
    const double x_lo = geometry.x_min(), x_hi = geometry.x_max(), H = geometry.height();
    double       along = 0., dist = 0.;
    switch (vp.edge)
      {
        case Notch::Face::bottom:
          along = p[0], dist = p[1];
          break;
        case Notch::Face::top:
          along = p[0], dist = H - p[1];
          break;
        case Notch::Face::left:
          along = p[1], dist = p[0] - x_lo;
          break;
        case Notch::Face::right:
          along = p[1], dist = x_hi - p[0];
          break;
      }
    const double       tol = 1e-9 * params.dx;
    const unsigned int dn = (vp.edge == Notch::Face::bottom || vp.edge == Notch::Face::top) ? 1 : 0;
    return dist < spacing[dn] && along >= vp.from - tol && along <= vp.to + tol;
  }

  // The particle fields at rest: current = reference positions, zero
  // velocity and force, reference density, initial material state.
  template <int dim>
  void
  SPHSolver<dim>::init_particle_fields(const double mass)
  {
    const std::size_t N = X.size();
    x                   = X;
    v.assign(N, Tensor<1, dim>());
    f_total.assign(N, Tensor<1, dim>());
    xsph_dv.assign(N, Tensor<1, dim>());
    m.assign(N, mass);
    rho.assign(N, rho0);
    rho_next.assign(N, rho0);
    c.assign(N, c_ref);
    states.assign(N, material.initial_state());
    Pst.assign(N, Tensor<2, dim>());
    damage.assign(N, 0.);
    psize.assign(N, 1.);
    hg_scale.assign(N, 1.);
    Fdef.assign(N, Tensor<2, dim>(dealii::unit_symmetric_tensor<dim>()));
    R.assign(N, SymmetricTensor<2, dim>());
    broken_count.assign(N, 0);
  }

  // Spring network: the immediate lattice neighbours (offsets in {-1, 0,
  // 1}^dim), not across a notch (the segment must stay in the body), never
  // between two wall particles; sorted by (i, j), so that the pair loops
  // stream through the particles.
  template <int dim>
  void
  SPHSolver<dim>::build_spring_network(const Lattice &lattice)
  {
    // (The outline is a rectangle: only notches can come between two
    // particles. A segment through a notch tip counts as across it.)
    auto line_of_sight = [&](const Tensor<1, dim> &a, const Tensor<1, dim> &b) {
      return !geometry.segment_touches_notch(a[0], a[1], b[0], b[1]);
    };
    const auto &n = lattice.n;
    for (long i = 0; i < n[0]; ++i)
      for (long j = lattice.j_lo; j < lattice.j_hi; ++j)
        for (long k = 0; k < n[2]; ++k)
          {
            const long p = lattice.grid[lattice.index(i, j, k)];
            if (p < 0)
              continue;
            for (long di = -1; di <= 1; ++di)
              for (long dj = -1; dj <= 1; ++dj)
                for (long dk = (dim == 3 ? -1 : 0); dk <= (dim == 3 ? 1 : 0); ++dk)
                  {
                    const long ii = i + di, jj = j + dj, kk = k + dk;
                    if (!lattice.contains(ii, jj, kk))
                      continue;
                    const long q = lattice.grid[lattice.index(ii, jj, kk)];
                    if (q <= p)
                      continue;
                    if (is_wall[p] && is_wall[q])
                      continue;
                    if (!is_wall[p] && !is_wall[q] && !line_of_sight(X[p], X[q]))
                      continue;
                    pair_i.push_back(std::uint32_t(p));
                    pair_j.push_back(std::uint32_t(q));
                  }
          }
    std::vector<std::size_t> order(pair_i.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return pair_i[a] != pair_i[b] ? pair_i[a] < pair_i[b] : pair_j[a] < pair_j[b];
    });
    std::vector<std::uint32_t> pi(order.size()), pj(order.size());
    for (std::size_t k = 0; k < order.size(); ++k)
      pi[k] = pair_i[order[k]], pj[k] = pair_j[order[k]];
    pair_i.swap(pi);
    pair_j.swap(pj);
  }

  // Counters and energy accumulators of a new run.
  template <int dim>
  void
  SPHSolver<dim>::reset_bookkeeping()
  {
    broken.clear();
    first_break          = -1.;
    current_time         = 0.;
    viscous_work         = 0.;
    hourglass_work_total = 0.;
    eroded_energy        = 0.;
    eroded_plastic       = 0.;
    n_lost               = 0;
    external_work        = 0.;
    contact_potential    = 0.;
    slave_work           = 0.;
    n_rebuilds           = 0;
    forces_computed      = false;
    fault_message.clear();
  }

  template <int dim>
  void
  SPHSolver<dim>::set_initial_velocity(const std::function<Tensor<1, 3>(const Point<3> &)> &field)
  {
    for (std::size_t i = 0; i < n_particles(); ++i)
      if (kind(i) == Kind::free)
        {
          Point<3> p;
          for (unsigned int d = 0; d < dim; ++d)
            p[d] = X[i][d];
          const Tensor<1, 3> u = field(p);
          for (unsigned int d = 0; d < dim; ++d)
            v[i][d] = u[d];
        }
  }

  template <int dim>
  void
  SPHSolver<dim>::build_incidence()
  {
    const std::size_t N = n_particles(), P = pair_i.size();
    inc_offset.assign(N + 1, 0);
    for (std::size_t k = 0; k < P; ++k)
      ++inc_offset[pair_i[k] + 1], ++inc_offset[pair_j[k] + 1];
    for (std::size_t i = 0; i < N; ++i)
      inc_offset[i + 1] += inc_offset[i];
    inc_entry.resize(inc_offset[N]);
    std::vector<std::uint32_t> fill(inc_offset.begin(), inc_offset.end() - 1);
    pair_slot_i.resize(P);
    pair_slot_j.resize(P);
    for (std::size_t k = 0; k < P; ++k)
      {
        pair_slot_i[k]               = fill[pair_i[k]];
        inc_entry[fill[pair_i[k]]++] = std::uint32_t(k);
        pair_slot_j[k]               = fill[pair_j[k]];
        inc_entry[fill[pair_j[k]]++] = std::uint32_t(k) | second_bit;
      }
    inc_w.assign(inc_entry.size(), Tensor<1, dim>());
    inc_t.assign(inc_entry.size(), Tensor<1, dim>());
    is_face.assign(N, 0);
    all_reference_dirty = true;
    build_partners();
  }

  template <int dim>
  void
  SPHSolver<dim>::build_partners()
  {
    inc_partner.resize(inc_entry.size());
    for (std::size_t en = 0; en < inc_entry.size(); ++en)
      {
        const std::uint32_t k = inc_entry[en] & index_mask;
        inc_partner[en]       = (inc_entry[en] & second_bit) ? pair_i[k] : pair_j[k];
      }
  }

  template <int dim>
  void
  SPHSolver<dim>::init_pair_arrays()
  {
    const std::size_t P = pair_i.size();
    pair_f.assign(P, 1.);
    pair_damage.assign(P, 0.);
    pair_F.assign(P, 0.);
    pair_W.assign(P, 0.);
    pair_F0.resize(P);
    pair_W0.resize(P);
    pair_force.assign(P, Tensor<1, dim>());
    pair_changed.assign(P, 0);
    pair_rbreak.assign(P, std::numeric_limits<double>::infinity());
    pair_X0.resize(P);
    pair_hg.resize(P);
    // Hourglass stiffness of a pair: c_hg E A_i A_j W0 / (r0^2 ks), A = ks m/rho0
    // (an area in 2D): about c_hg E breadth per pair in 2D, c_hg E dx in 3D.
    const double c_hg = params.hourglass_control * material.youngs_modulus() / (rho0 * rho0);
    for (std::size_t k = 0; k < P; ++k)
      {
        double w;
        pair_X0[k] = X[pair_j[k]] - X[pair_i[k]];
        pair_F0[k] = kernel.evaluate(pair_X0[k].norm(), w);
        pair_W0[k] = w;
        pair_hg[k] = c_hg * ks * m[pair_i[k]] * m[pair_j[k]] * w / pair_X0[k].norm_square();
      }
  }

  template <int dim>
  bool
  SPHSolver<dim>::reference_dirty(const std::size_t i) const
  {
    if (all_reference_dirty)
      return true;
    for (std::uint32_t en = inc_offset[i]; en < inc_offset[i + 1]; ++en)
      if (pair_changed[inc_entry[en] & index_mask])
        return true;
    return false;
  }

  template <int dim>
  void
  SPHSolver<dim>::update_reference_weights(const std::size_t i)
  {
    const std::uint32_t e0 = inc_offset[i], e1 = inc_offset[i + 1];
    Tensor<2, dim>      B0;
    Tensor<1, dim>      moment0; // zero for a symmetric (interior) neighbourhood
    unsigned int        n_active = 0;
    for (std::uint32_t en = e0; en < e1; ++en)
      {
        const std::uint32_t k = inc_entry[en] & index_mask;
        const double        f = pair_f[k];
        if (f == 0. || pair_F0[k] == 0.)
          continue;
        const std::uint32_t  j   = inc_partner[en];
        const Tensor<1, dim> Xij = X[i] - X[j];
        const Tensor<1, dim> g0  = pair_F0[k] * Xij;
        const double         fV0 = f * ks * m[j] / rho0;
        for (unsigned int a = 0; a < dim; ++a)
          for (unsigned int c2 = 0; c2 < dim; ++c2)
            B0[a][c2] -= fV0 * g0[a] * Xij[c2];
        moment0 += fV0 * g0;
        ++n_active;
      }
    // Face particle: a one-sided neighbourhood (|sum V0 grad W0| h above 0.02;
    // about 0.3 on a lattice face, 0 inside).
    if (params.gradient_correction == GradientCorrection::quadratic_surface &&
        moment0.norm() * h > 0.02 && n_active >= QuadraticFit<dim>::n_basis)
      {
        QuadraticFit<dim> fit;
        for (std::uint32_t en = e0; en < e1; ++en)
          {
            const std::uint32_t k = inc_entry[en] & index_mask;
            if (pair_f[k] == 0. || pair_W0[k] == 0.)
              continue;
            const std::uint32_t j = inc_partner[en];
            fit.add(X[j] - X[i], pair_f[k] * pair_W0[k] * ks * m[j] / rho0, h);
          }
        if (fit.factorize())
          {
            for (std::uint32_t en = e0; en < e1; ++en)
              {
                const std::uint32_t k = inc_entry[en] & index_mask;
                const std::uint32_t j = inc_partner[en];
                inc_t[en]             = (pair_f[k] == 0. || pair_W0[k] == 0.) ?
                                          Tensor<1, dim>() :
                                          fit.weight(X[j] - X[i], pair_f[k] * pair_W0[k] * ks * m[j] / rho0, h);
              }
            is_face[i] = 1;
            return;
          }
      }
    is_face[i]              = 0;
    const Tensor<2, dim> C0 = correction_matrix(B0, params.correction_threshold);
    for (std::uint32_t en = e0; en < e1; ++en)
      {
        const std::uint32_t k = inc_entry[en] & index_mask;
        const double        f = pair_f[k];
        if (f == 0. || pair_F0[k] == 0.)
          {
            inc_t[en] = Tensor<1, dim>();
            continue;
          }
        const std::uint32_t j = inc_partner[en];
        inc_t[en]             = (f * ks * m[j] / rho0 * pair_F0[k]) * (C0 * (X[i] - X[j]));
      }
  }

  template <int dim>
  void
  SPHSolver<dim>::set_kind(const std::size_t i, const Kind k)
  {
    AssertIndexRange(i, n_particles());
    kinds[i] = static_cast<unsigned char>(k);
    if (k == Kind::fixed)
      v[i] = Tensor<1, dim>();
    if (k != Kind::free)
      is_prescribed[i] = 0;
    x_at_build.clear(); // the lists exclude fixed-fixed and slave-slave pairs: rebuild
    all_reference_dirty = true;
  }

  // =================================================================
  // Neighbour lists: full-support pairs, contact candidates
  // =================================================================

  template <int dim>
  bool
  SPHSolver<dim>::needs_rebuild() const
  {
    if (x_at_build.size() != x.size())
      return true;
    const double               lim = 0.25 * std::pow(params.neighbour_skin * params.dx, 2);
    const std::size_t          nb  = ThreadPool::n_blocks(n_particles(), block_size);
    std::vector<unsigned char> flag(nb, 0);
    team.for_blocks(
      n_particles(), block_size,
      [&](std::size_t kb, std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i)
          if ((x[i] - x_at_build[i]).norm_square() > lim)
            {
              flag[kb] = 1;
              return;
            }
      },
      cheap_per_thread);
    return std::any_of(flag.begin(), flag.end(), [](unsigned char f) { return f != 0; });
  }

  // Cell list of the current positions (cells of size Rc, counting sort,
  // stable: the particles of a cell in increasing order).
  template <int dim>
  struct SPHSolver<dim>::CellList
  {
    Tensor<1, dim>             lo;
    double                     size = 1.;
    std::array<long, 3>        nc   = {{1, 1, 1}};
    std::vector<std::uint32_t> start, items;

    long
    coordinate(const Tensor<1, dim> &p, const unsigned int d) const
    {
      return std::min(nc[d] - 1, std::max(0L, long((p[d] - lo[d]) / size)));
    }
  };

  template <int dim>
  typename SPHSolver<dim>::CellList
  SPHSolver<dim>::make_cell_list(const double Rc) const
  {
    const std::size_t N = n_particles();
    CellList          cells;
    cells.size        = Rc;
    Tensor<1, dim> lo = x[0], hi = x[0];
    for (const auto &p : x)
      for (unsigned int d = 0; d < dim; ++d)
        lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
    cells.lo = lo;
    auto &nc = cells.nc;
    for (unsigned int d = 0; d < dim; ++d)
      nc[d] = std::max(1L, std::min(long(1) << 20, long((hi[d] - lo[d]) / Rc) + 1));
    const std::size_t          n_cells = std::size_t(nc[0]) * nc[1] * nc[2];
    std::vector<std::uint32_t> cell_of(N);
    cells.start.assign(n_cells + 1, 0);
    cells.items.resize(N);
    for (std::size_t i = 0; i < N; ++i)
      {
        std::size_t cidx = 0;
        for (unsigned int d = 0; d < dim; ++d)
          cidx = cidx * nc[d] + cells.coordinate(x[i], d);
        cell_of[i] = std::uint32_t(cidx);
        ++cells.start[cidx + 1];
      }
    for (std::size_t k = 0; k < n_cells; ++k)
      cells.start[k + 1] += cells.start[k];
    std::vector<std::uint32_t> fill(cells.start.begin(), cells.start.end() - 1);
    for (std::size_t i = 0; i < N; ++i)
      cells.items[fill[cell_of[i]]++] = std::uint32_t(i);
    return cells;
  }

  // Whether the pair (i, j) goes into the rebuilt list: full support, a
  // pair within Rc not across a notch; pseudo-spring mode, a contact
  // candidate within Rc that is not a spring (broken springs are handled in
  // the spring loop).
  template <int dim>
  bool
  SPHSolver<dim>::wanted_in_list(const std::size_t i, const std::size_t j, const double R2) const
  {
    const bool full = params.neighbours == Neighbours::full_support;
    const Kind ki = kind(i), kj = kind(j);
    if (ki != Kind::free && kj != Kind::free && !(full && ki == Kind::slave && kj == Kind::slave))
      return false; // fixed-fixed, fixed-slave (and slave-slave contact) never act
    if ((x[i] - x[j]).norm_square() >= R2)
      return false;
    if (full)
      {
        // Not across a notch: the reference segment must stay in the body
        // (wall particles are outside the body; skip the test for them).
        if (ki == Kind::fixed || kj == Kind::fixed)
          return true;
        return !geometry.segment_touches_notch(X[i][0], X[i][1], X[j][0], X[j][1]);
      }
    for (std::uint32_t e = inc_offset[i]; e < inc_offset[i + 1]; ++e)
      {
        const std::uint32_t k     = inc_entry[e] & index_mask;
        const std::uint32_t other = (inc_entry[e] & second_bit) ? pair_i[k] : pair_j[k];
        if (other == j)
          return false;
      }
    return true;
  }

  // The pairs (i, j > i) within Rc that wanted_in_list() accepts, in two
  // passes over the particles (count, fill): ordered by i, then j.
  template <int dim>
  void
  SPHSolver<dim>::find_close_pairs(const double                Rc,
                                   std::vector<std::uint32_t> &li,
                                   std::vector<std::uint32_t> &lj) const
  {
    const std::size_t N     = n_particles();
    const double      R2    = Rc * Rc;
    const CellList    cells = make_cell_list(Rc);
    const auto       &nc    = cells.nc;

    std::vector<std::uint32_t> count(N + 1, 0);
    auto                       scan = [&](std::size_t i, auto &&emit) {
      std::array<long, 3> ci = {{0, 0, 0}};
      for (unsigned int d = 0; d < dim; ++d)
        ci[d] = cells.coordinate(x[i], d);
      for (long a = std::max(0L, ci[0] - 1); a <= std::min(nc[0] - 1, ci[0] + 1); ++a)
        for (long b = std::max(0L, ci[1] - 1); b <= std::min(nc[1] - 1, ci[1] + 1); ++b)
          for (long cc = (dim == 3 ? std::max(0L, ci[2] - 1) : 0);
               cc <= (dim == 3 ? std::min(nc[2] - 1, ci[2] + 1) : 0); ++cc)
            {
              const std::size_t cidx =
                dim == 3 ? (std::size_t(a) * nc[1] + b) * nc[2] + cc : std::size_t(a) * nc[1] + b;
              for (std::uint32_t s = cells.start[cidx]; s < cells.start[cidx + 1]; ++s)
                {
                  const std::uint32_t j = cells.items[s];
                  if (j > i && wanted_in_list(i, j, R2))
                    emit(j);
                }
            }
    };
    team.parallel_for(N, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i)
        {
          std::uint32_t cnt = 0;
          scan(i, [&](std::uint32_t) { ++cnt; });
          count[i + 1] = cnt;
        }
    });
    for (std::size_t i = 0; i < N; ++i)
      count[i + 1] += count[i];
    li.assign(count[N], 0);
    lj.assign(count[N], 0);
    team.parallel_for(N, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i)
        {
          std::uint32_t pos = count[i];
          scan(i, [&](std::uint32_t j) {
            li[pos] = std::uint32_t(i);
            lj[pos] = j;
            ++pos;
          });
          std::sort(lj.begin() + count[i], lj.begin() + count[i + 1]);
        }
    });
  }

  template <int dim>
  void
  SPHSolver<dim>::rebuild_neighbour_lists()
  {
    const bool   full = params.neighbours == Neighbours::full_support;
    const double skin = params.neighbour_skin * params.dx;
    const double Rc   = (full ? kernel.support() : contact_distance) + skin;

    std::vector<std::uint32_t> li, lj;
    find_close_pairs(Rc, li, lj);
    if (full)
      {
        pair_i.swap(li);
        pair_j.swap(lj);
        const std::size_t P = pair_i.size();
        init_pair_arrays();
        // Spring factors of the new list from the current particle damage.
        for (std::size_t k = 0; k < P; ++k)
          {
            const double Di = particle_damage(pair_i[k]), Dj = particle_damage(pair_j[k]);
            const double D =
              params.spring_damage == SpringDamage::mean ? 0.5 * (Di + Dj) : std::max(Di, Dj);
            pair_damage[k] = D;
            pair_f[k]      = spring_factor_law(D, 1.);
          }
        build_incidence();
        cand_i.clear();
        cand_j.clear();
      }
    else
      {
        cand_i.swap(li);
        cand_j.swap(lj);
      }
    build_candidate_incidence();
    x_at_build = x;
    ++n_rebuilds;
  }

  // Incidence (CSR) of the contact candidates, as that of the pairs.
  template <int dim>
  void
  SPHSolver<dim>::build_candidate_incidence()
  {
    const std::size_t N = n_particles();
    cand_force.assign(cand_i.size(), Tensor<1, dim>());
    cand_offset.assign(N + 1, 0);
    for (std::size_t k = 0; k < cand_i.size(); ++k)
      ++cand_offset[cand_i[k] + 1], ++cand_offset[cand_j[k] + 1];
    for (std::size_t i = 0; i < N; ++i)
      cand_offset[i + 1] += cand_offset[i];
    cand_entry.resize(cand_offset[N]);
    std::vector<std::uint32_t> fill(cand_offset.begin(), cand_offset.end() - 1);
    for (std::size_t k = 0; k < cand_i.size(); ++k)
      {
        cand_entry[fill[cand_i[k]]++] = std::uint32_t(k);
        cand_entry[fill[cand_j[k]]++] = std::uint32_t(k) | second_bit;
      }
  }

  // =================================================================
  // Time stepping
  // =================================================================

  template <int dim>
  void
  SPHSolver<dim>::kick(const double half_dt, const double time)
  {
    const auto &vp = geometry.velocity_patch;
    double      s  = vp.rise_time > 0 ? std::min(1., time / vp.rise_time) : 1.;
    if (time > vp.duration)
      s = 0.;
    Tensor<1, dim> v_patch;
    for (unsigned int d = 0; d < dim; ++d)
      v_patch[d] = s * vp.velocity[d];

    const std::size_t   nb = ThreadPool::n_blocks(n_particles(), block_size);
    std::vector<double> dke(nb, 0.);
    team.for_blocks(
      n_particles(), block_size,
      [&](std::size_t kb, std::size_t b, std::size_t e) {
        double acc = 0.;
        for (std::size_t i = b; i < e; ++i)
          switch (kind(i))
            {
              case Kind::free:
                if (is_prescribed[i])
                  {
                    acc += 0.5 * m[i] * (v_patch.norm_square() - v[i].norm_square());
                    v[i] = v_patch;
                  }
                else
                  v[i] += (half_dt / m[i]) * f_total[i];
                break;
              case Kind::fixed:
                v[i] = Tensor<1, dim>();
                break;
              case Kind::slave:
                break;
            }
        dke[kb] = acc;
      },
      cheap_per_thread);
    for (const double d : dke)
      external_work += d;
  }

  template <int dim>
  void
  SPHSolver<dim>::drift(const double dt)
  {
    const bool xsph = params.xsph && forces_computed;
    if (xsph)
      {
        // v_hat_i = v_i + eps sum_j f_ij (m_j / rho_bar) (v_j - v_i) W_ij, with
        // W_ij from the last compute_forces (the positions have not changed).
        const double eps = params.xsph_epsilon;
        team.parallel_for(
          n_particles(),
          [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i)
              {
                Tensor<1, dim> dv;
                if (kind(i) == Kind::free && !is_prescribed[i])
                  for (std::uint32_t en = inc_offset[i]; en < inc_offset[i + 1]; ++en)
                    {
                      const std::uint32_t k = inc_entry[en] & index_mask;
                      const std::uint32_t j = inc_partner[en];
                      if (pair_f[k] == 0. || pair_W[k] == 0.)
                        continue;
                      dv += (pair_f[k] * ks * m[j] * pair_W[k] * 2. / (rho[i] + rho[j])) *
                            (v[j] - v[i]);
                    }
                xsph_dv[i] = eps * dv;
              }
          },
          cheap_per_thread);
      }
    team.parallel_for(
      n_particles(),
      [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i)
          if (kind(i) == Kind::free)
            x[i] += dt * (xsph ? v[i] + xsph_dv[i] : v[i]);
      },
      cheap_per_thread);
  }

  template <int dim>
  double
  SPHSolver<dim>::spring_factor_law(const double D, const double f_old) const
  {
    if (D >= params.critical_damage)
      return 0.;
    double       f = 1.;
    const double w = params.softening_window;
    if (w > 0. && D > params.critical_damage - w)
      f = (params.critical_damage - D) / w;
    return std::min(f, f_old);
  }

  template <int dim>
  void
  SPHSolver<dim>::inject_nan()
  {
    for (std::size_t i = 0; i < n_particles(); ++i)
      if (kind(i) == Kind::free)
        {
          v[i] *= std::numeric_limits<double>::quiet_NaN();
          return;
        }
  }

  template <int dim>
  std::string
  SPHSolver<dim>::non_finite_location() const
  {
    const auto finite = [](const Tensor<1, dim> &t) {
      for (unsigned int d = 0; d < dim; ++d)
        if (!std::isfinite(t[d]))
          return false;
      return true;
    };
    for (std::size_t i = 0; i < n_particles(); ++i)
      {
        const MaterialPointState &st   = states[i];
        bool                      s_ok = std::isfinite(st.p);
        for (unsigned int k = 0; k < 3; ++k)
          for (unsigned int l = k; l < 3; ++l)
            s_ok = s_ok && std::isfinite(st.S[k][l]);
        const char *field = !finite(x[i])          ? "position" :
                            !finite(v[i])          ? "velocity" :
                            !std::isfinite(rho[i]) ? "density" :
                            !s_ok                  ? "stress" :
                                                     nullptr;
        if (field)
          return internal::concat("SPH ", field, " of particle ", i, " at ", point_text(x[i]),
                                  " (reference position ", point_text(X[i]), ")");
      }
    return "";
  }

  // =================================================================
  // Forces: the phases of compute_forces
  // =================================================================

  // Per-block partial sums of one compute_forces, added in block order.
  template <int dim>
  struct SPHSolver<dim>::StepSums
  {
    std::vector<double>        visc, cpot, hgw, slw; ///< per pair block
    std::vector<std::uint32_t> n_new;                ///< springs broken in the pair block
    std::vector<double>        cand_cpot;            ///< per contact candidate block
  };

  // The material updates of one particle block, done together after the
  // gradient pass (Material::update_points: elastic-first and
  // continued-flow updates in SIMD lanes; 2D).
  template <int dim>
  struct SPHSolver<dim>::MaterialBatch
  {
    alignas(64) double L[4][block_size], rr[block_size];
    MaterialPointState *state[block_size];
    std::uint32_t       index[block_size];
    unsigned int        n = 0;
  };

  // Constants of the particle pass (2), computed once per call outside
  // the block loop.
  template <int dim>
  struct SPHSolver<dim>::ParticleConstants
  {
    bool               pstress;        ///< plane stress
    GradientCorrection correction;     ///< sph/gradient correction
    double             thr;            ///< sph/correction threshold
    double             inv_rho0;       ///< 1/rho0
    double             c_scale;        ///< c = c_ref c(rr3) / c(1)
    bool               walls_stressed; ///< sph/wall stress
  };

  // Raw pointers to the arrays of the pair loop, taken once per block: the
  // stores of the loop cannot alias the member vectors.
  template <int dim>
  struct SPHSolver<dim>::PairArrays
  {
    explicit PairArrays(SPHSolver &s)
      : pi(s.pair_i.data())
      , pj(s.pair_j.data())
      , kd(s.kinds.data())
      , Dp(s.damage.data())
      , pf(s.pair_f.data())
      , pdam(s.pair_damage.data())
      , pch(s.pair_changed.data())
      , pF(s.pair_F.data())
      , phg(s.pair_hg.data())
      , xp(s.x.data())
      , vp(s.v.data())
      , X0p(s.pair_X0.data())
      , Pp(s.Pst.data())
      , Fp(s.Fdef.data())
      , wp(s.inc_w.data())
      , si(s.pair_slot_i.data())
      , sj(s.pair_slot_j.data())
      , cp(s.c.data())
      , rp(s.rho.data())
      , mp(s.m.data())
      , fout(s.pair_force.data())
      , rbreak(s.pair_rbreak.data())
      , hgs(s.hg_scale.data())
      , sz(s.psize.data())
    {}
    const std::uint32_t *const  pi;
    const std::uint32_t *const  pj;
    const unsigned char *const  kd;
    const double *const         Dp;
    double *const               pf;
    double *const               pdam;
    unsigned char *const        pch;
    const double *const         pF;
    const double *const         phg;
    const Tensor<1, dim> *const xp;
    const Tensor<1, dim> *const vp;
    const Tensor<1, dim> *const X0p;
    const Tensor<2, dim> *const Pp;
    const Tensor<2, dim> *const Fp;
    const Tensor<1, dim> *const wp;
    const std::uint32_t *const  si;
    const std::uint32_t *const  sj;
    const double *const         cp;
    const double *const         rp;
    const double *const         mp;
    Tensor<1, dim> *const       fout;
    double *const               rbreak;
    const double *const         hgs;
    const double *const         sz;
  };

  template <int dim>
  void
  SPHSolver<dim>::compute_forces(const double dt, Striker *striker)
  {
    fault_message.clear();
    current_time += dt;
    if (needs_rebuild())
      rebuild_neighbour_lists();
    const std::size_t nb  = ThreadPool::n_blocks(n_particles(), block_size);
    const std::size_t npb = ThreadPool::n_blocks(pair_i.size(), block_size);
    block_fault.assign(std::max(nb, npb), std::string());

    StepSums sums;
    evaluate_kernels();              // (1)
    update_particles(dt);            // (2)
    average_damage();                // (2b)
    compute_pair_forces(sums);       // (3)
    compute_candidate_contact(sums); // (4)
    gather_forces();                 // (5)
    add_striker_contact(striker);    // (6)
    update_bookkeeping(dt, sums);    // (7)
    forces_computed = true;
  }

  // (2b) With a nonlocal length l: the damage that acts (damage[], read by
  // the springs) is the average of the particles' local drivers over the
  // reference ball of radius l, among the particles that see each other
  // through the material; wall particles take no part. The weights are
  // built at the first step (the particle kinds are final then).
  template <int dim>
  void
  SPHSolver<dim>::average_damage()
  {
    if (!nonlocal_on())
      return;
    const std::size_t N = n_particles();
    if (nonlocal.n_rows() != N)
      {
        std::vector<NonlocalAverage::Position> p(N, {{0., 0., 0.}});
        std::vector<double>                    vol(N, 0.);
        for (std::size_t i = 0; i < N; ++i)
          {
            for (unsigned int d = 0; d < dim; ++d)
              p[i][d] = X[i][d];
            vol[i] = kind(i) == Kind::fixed ? 0. : m[i];
          }
        nonlocal.build(p, vol, N, material.nonlocal_length(),
                       [this](const NonlocalAverage::Position &a,
                              const NonlocalAverage::Position &b) {
                         return !geometry.segment_touches_notch(a[0], a[1], b[0], b[1]);
                       });
      }
    damage_driver.resize(N);
    for (std::size_t i = 0; i < N; ++i)
      damage_driver[i] = states[i].damage;
    // Only the rows within reach of a positive driver (the others are 0).
    nonlocal.average(damage_driver.data(), damage.data(), team);
  }

  // (1) Kernel values and gradient factors per pair at the current
  // positions; kernel volumes ks m_j / rho_j, once per particle rather than
  // at each of its pairs (a division each).
  template <int dim>
  void
  SPHSolver<dim>::evaluate_kernels()
  {
    team.parallel_for(
      pair_i.size(),
      [&](std::size_t b, std::size_t e) {
        for (std::size_t k = b; k < e; ++k)
          {
            const double r = (x[pair_i[k]] - x[pair_j[k]]).norm();
            double       w;
            pair_F[k] = kernel.evaluate(r, w);
            pair_W[k] = w;
          }
      },
      cheap_per_thread);

    vol.resize(n_particles());
    team.parallel_for(
      n_particles(),
      [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i)
          vol[i] = ks * m[i] / rho[i];
      },
      cheap_per_thread);
  }

  template <int dim>
  void
  SPHSolver<dim>::material_fault(const std::size_t     kb,
                                 const std::size_t     i,
                                 const std::exception &ex)
  {
    if (block_fault[kb].empty())
      block_fault[kb] = internal::concat("sph: material update failed at particle ", i, " at ",
                                         point_text(x[i]), ": ", ex.what());
  }

  // (2) Per particle: gradient weights w_e of its pairs, velocity gradient,
  // continuity, material update over dt (free particles, and wall particles
  // when they carry stress), stress term of the pair forces, deformation
  // gradient (hourglass control, face stencils). Kernel sums use the kernel
  // mass ks m (mass per unit breadth in 2D), so that V = ks m / rho is an
  // area in 2D and sum V W = 1.
  template <int dim>
  void
  SPHSolver<dim>::update_particles(const double dt)
  {
    const std::size_t       N              = n_particles();
    const ParticleConstants consts         = {material.stress_state() == StressState::plane_stress,
                                              params.gradient_correction,
                                              params.correction_threshold,
                                              1. / rho0,
                                              c_ref / c_ratio_ref,
                                              params.wall_stress};
    const auto              correction     = params.gradient_correction;
    const double            thr            = params.correction_threshold;
    const double            inv_rho0       = 1. / rho0;
    const bool              walls_stressed = params.wall_stress;

    team.for_blocks(N, block_size, [&](std::size_t kb, std::size_t b, std::size_t e) {
      // The block's material updates are done together after the first
      // pass (Material::update_points: elastic-first and continued-flow
      // updates in SIMD lanes).
      MaterialBatch batch;
      for (std::size_t i = b; i < e; ++i)
        {
          if (reference_dirty(i))
            update_reference_weights(i);
          const Kind            ki = kind(i);
          const Tensor<1, dim> &xi = x[i];
          const Tensor<1, dim> &vi = v[i];
          const std::uint32_t   e0 = inc_offset[i], e1 = inc_offset[i + 1];

          // Deformation gradient from the reference (TL) weights t_e. Face
          // particles need it first (below); the others get it in the
          // pass over their pairs.
          Tensor<2, dim> Fd;
          const auto     add_F = [&](const std::uint32_t en, const Tensor<1, dim> &xji) {
            const Tensor<1, dim> &t = inc_t[en];
            for (unsigned int a = 0; a < dim; ++a)
              for (unsigned int c2 = 0; c2 < dim; ++c2)
                Fd[a][c2] += xji[a] * t[c2];
          };
          const auto partner = [&](const std::uint32_t en) { return inc_partner[en]; };
          const bool have_F  = is_face[i];
          if (have_F)
            for (std::uint32_t en = e0; en < e1; ++en)
              add_F(en, x[partner(en)] - xi);

          // Face particles: pushed-forward quadratic weights w = F^-T t_e
          // (L = dF/dt F^-1, exact for quadratic fields such as bending;
          // weights fitted at the current positions instead make the
          // one-sided stencil unstable under stress). Elsewhere: the
          // updated-Lagrangian corrected kernel gradient.
          // Only while F is moderate (0.5 < J < 2, stretch ratio below 3): near
          // a crack tip or in heavy plastic flow the reference stencil no
          // longer describes the neighbourhood, and the updated-Lagrangian
          // weights take over.
          bool           pushed = false;
          Tensor<2, dim> FinvT;
          if (is_face[i])
            {
              const double J = dealii::determinant(Fd);
              if (J > 0.5 && J < 2.)
                {
                  const Tensor<2, dim> Fi = dealii::invert(Fd);
                  // ||F||_F ||F^-1||_F >= condition number; dim for F = I.
                  if (Fd.norm() * Fi.norm() < 3. * dim)
                    {
                      FinvT  = dealii::transpose(Fi);
                      pushed = true;
                    }
                }
            }

          Tensor<2, dim> L;
          double         drho = 0.;
          if (!pushed && correction != GradientCorrection::none)
            {
              // Corrected kernel gradient w_e = s_e C x_ij (s_e = f V_j
              // F_ij, C = B^-1). C is the same for all pairs of i, so one
              // pass over the pairs gives B and the two sums that become
              // L = sum v_ji (x) w_e = (sum s v_ji (x) x_ij) C^T and
              // drho = -sum rho_j v_ji . w_e = -C : (sum s rho_j v_ji (x) x_ij).
              Tensor<2, dim> Bm, A, Ar;
              for (std::uint32_t en = e0; en < e1; ++en)
                {
                  const std::uint32_t  k   = inc_entry[en] & index_mask;
                  const std::uint32_t  j   = partner(en);
                  const Tensor<1, dim> xji = x[j] - xi;
                  if (!have_F)
                    add_F(en, xji);
                  const double         f = pair_f[k], F = pair_F[k];
                  const double         s   = (f != 0. && F != 0.) ? f * vol[j] * F : 0.;
                  const Tensor<1, dim> vji = v[j] - vi;
                  const double         sr  = s * rho[j];
                  for (unsigned int a = 0; a < dim; ++a)
                    for (unsigned int c2 = 0; c2 < dim; ++c2)
                      {
                        Bm[a][c2] -= s * xji[a] * xji[c2];
                        A[a][c2] -= s * vji[a] * xji[c2];
                        Ar[a][c2] -= sr * vji[a] * xji[c2];
                      }
                  inc_w[en] = -s * xji; // s x_ij; times C below
                }
              const Tensor<2, dim> C = correction_matrix(Bm, thr);
              for (unsigned int a = 0; a < dim; ++a)
                for (unsigned int c2 = 0; c2 < dim; ++c2)
                  {
                    drho -= C[a][c2] * Ar[a][c2];
                    for (unsigned int d2 = 0; d2 < dim; ++d2)
                      L[a][c2] += A[a][d2] * C[c2][d2];
                  }
              for (std::uint32_t en = e0; en < e1; ++en)
                inc_w[en] = C * inc_w[en];
            }
          else
            {
              // Pushed-forward weights, or plain kernel gradients.
              for (std::uint32_t en = e0; en < e1; ++en)
                {
                  const std::uint32_t  k   = inc_entry[en] & index_mask;
                  const std::uint32_t  j   = partner(en);
                  const Tensor<1, dim> xji = x[j] - xi;
                  if (!have_F)
                    add_F(en, xji);
                  const double   f = pair_f[k];
                  const double   F = pair_F[k];
                  Tensor<1, dim> w;
                  if (f != 0.)
                    {
                      if (pushed)
                        w = FinvT * inc_t[en];
                      else if (F != 0.)
                        w = (-f * vol[j] * F) * xji;
                      const Tensor<1, dim> vji = v[j] - vi;
                      for (unsigned int a = 0; a < dim; ++a)
                        for (unsigned int c2 = 0; c2 < dim; ++c2)
                          L[a][c2] += vji[a] * w[c2];
                      drho -= rho[j] * (vji * w);
                    }
                  inc_w[en] = w;
                }
            }
          Fdef[i] = Fd;

          if (ki == Kind::free || (walls_stressed && ki == Kind::fixed))
            {
              rho_next[i] = rho[i] + dt * drho;
              if (!(rho_next[i] > 0.) || !std::isfinite(rho_next[i]))
                density_fault(kb, i);
              if constexpr (dim == 2)
                {
                  const unsigned int nu = batch.n;
                  batch.L[0][nu]        = L[0][0];
                  batch.L[1][nu]        = L[0][1];
                  batch.L[2][nu]        = L[1][0];
                  batch.L[3][nu]        = L[1][1];
                  batch.rr[nu]          = rho_next[i] * inv_rho0;
                  batch.state[nu]       = &states[i];
                  batch.index[nu]       = static_cast<std::uint32_t>(i);
                  ++batch.n;
                }
              else
                {
                  Tensor<2, 3> L3;
                  for (unsigned int a = 0; a < dim; ++a)
                    for (unsigned int c2 = 0; c2 < dim; ++c2)
                      L3[a][c2] = L[a][c2];
                  try
                    {
                      material.update(L3, dt, rho_next[i] * inv_rho0, states[i]);
                    }
                  catch (const std::exception &ex)
                    {
                      material_fault(kb, i, ex);
                    }
                }
            }
          else
            rho_next[i] = rho[i];
        }

      if constexpr (dim == 2)
        {
          const Material::PointErrorHandler on_error = [&](unsigned int          q,
                                                           const std::exception &ex) {
            material_fault(kb, batch.index[q], ex);
          };
          material.update_points(batch.n, batch.L[0], batch.L[1], batch.L[2], batch.L[3], dt,
                                 batch.rr, batch.state, &on_error);
        }

      particle_force_terms(consts, b, e);
    });
    rho.swap(rho_next);
    all_reference_dirty = false;
  }

  // A face particle's density fell to zero or below, or is not finite:
  // the first such fault of the block is kept, the particle keeps its
  // density.
  template <int dim>
  void
  SPHSolver<dim>::density_fault(const std::size_t kb, const std::size_t i)
  {
    if (block_fault[kb].empty())
      block_fault[kb] =
        internal::concat("sph: particle ", i, " at ", point_text(x[i]), " (reference position ",
                         point_text(X[i]), ") has density ", rho_next[i],
                         " kg/m^3 at t = ", current_time, " s.");
    rho_next[i] = rho[i];
  }

  // After the material update of the particles b..e-1: the stress terms of
  // their pair forces, artificial stress, sound speed, contact size, and the
  // particle copies the pair loop reads (damage, hourglass scale).
  template <int dim>
  void
  SPHSolver<dim>::particle_force_terms(const ParticleConstants &consts,
                                       const std::size_t        b,
                                       const std::size_t        e)
  {
    const bool   pstress  = consts.pstress;
    const double inv_rho0 = consts.inv_rho0;
    const double c_scale  = consts.c_scale;
    for (std::size_t i = b; i < e; ++i)
      {
        const Kind                ki     = kind(i);
        const MaterialPointState &st     = states[i];
        const double              lambda = pstress ? st.thickness_stretch : 1.;
        Tensor<2, dim>            sh;
        for (unsigned int a = 0; a < dim; ++a)
          for (unsigned int c2 = 0; c2 < dim; ++c2)
            sh[a][c2] = lambda * (st.S[a][c2] - (a == c2 ? st.p : 0.));
        // V_i sigma_hat_i / ks: the pair force on i is Pst_i w_ij - Pst_j w_ji.
        const double inv_rho = 1. / rho_next[i];
        Pst[i]               = (m[i] * inv_rho) * sh;
        damage[i]            = nonlocal_on() ? 0. : st.damage; // nonlocal: average_damage()
        // Hourglass control acts on particles whose springs are all intact:
        // once a spring broke, the particle's reference stencil changed and
        // the hourglass error would jump (and release work it never stored).
        hg_scale[i] = broken_count[i] == 0 ? 1. : 0.;
        // Contact size: shrinks with compression, never grows beyond dx.
        psize[i] = std::min(1., dim == 2 ? std::sqrt(rho0 * inv_rho) : std::cbrt(rho0 * inv_rho));
        if (params.artificial_stress)
          R[i] = (inv_rho * inv_rho) * artificial_stress(sh, params.artificial_stress_epsilon);
        if (ki != Kind::slave || !pstress)
          {
            const double rr3 = pstress ? rho_next[i] * inv_rho0 / lambda : rho_next[i] * inv_rho0;
            c[i]             = c_scale * material.sound_speed(rr3);
          }
      }
  }

  // (3) Per pair: spring damage and factor, pair force on pair_i (pair_j
  // gets minus), power of the numerical terms, contact of broken springs.
  template <int dim>
  void
  SPHSolver<dim>::compute_pair_forces(StepSums &sums)
  {
    const std::size_t npb = ThreadPool::n_blocks(pair_i.size(), block_size);
    sums.visc.assign(npb, 0.);
    sums.cpot.assign(npb, 0.);
    sums.hgw.assign(npb, 0.);
    sums.slw.assign(npb, 0.);
    sums.n_new.assign(npb, 0);
    // Viscosity regulariser; computed here, outside the block loop, so that
    // the compiler cannot fuse its product into the sums of the loop (the
    // results stay bitwise those of the single-function version).
    const double h2 = 0.01 * h * h;
    team.for_blocks(pair_i.size(), block_size, [&](std::size_t kb, std::size_t b, std::size_t e) {
      pair_forces_block(kb, b, e, h2, sums);
    });
  }

  template <int dim>
  void
  SPHSolver<dim>::pair_forces_block(const std::size_t kb,
                                    const std::size_t b,
                                    const std::size_t e,
                                    const double      h2,
                                    StepSums         &sums)
  {
    const PairArrays    a(*this);
    const unsigned char free_kind  = static_cast<unsigned char>(Kind::free);
    const unsigned char slave_kind = static_cast<unsigned char>(Kind::slave);
    double              pv = 0., pc = 0., ph = 0., ps = 0.;
    std::uint32_t       nn = 0;
    for (std::size_t k = b; k < e; ++k)
      {
        const std::uint32_t i = a.pi[k], j = a.pj[k];
        const unsigned char ki = a.kd[i], kj = a.kd[j];
        Tensor<1, dim>      fo;
        if (ki != free_kind && kj != free_kind)
          {
            a.fout[k] = fo;
            a.pch[k]  = 0;
            continue;
          }
        const Tensor<1, dim> xij   = a.xp[i] - a.xp[j];
        const Tensor<1, dim> vij   = a.vp[i] - a.vp[j];
        const double         r2    = xij.norm_square();
        const double         f_old = a.pf[k];
        const double         f     = spring_factor_step(a, k, i, j, ki, kj, r2, nn);
        a.pch[k]                   = f != f_old;
        a.pf[k]                    = f;
        if (f > 0.)
          {
            const double   F = a.pF[k];
            Tensor<1, dim> fa; // numerical (artificial) part
            if (F != 0.)
              {
                fo = a.Pp[i] * a.wp[a.si[k]] - a.Pp[j] * a.wp[a.sj[k]];
                // Free-slave pair: the power of the slave's stress on its
                // velocity difference to the free particle, which no
                // internal energy holds (see slave_stress_work()).
                if (kj == slave_kind)
                  ps += (a.Pp[j] * a.wp[a.sj[k]]) * vij;
                else if (ki == slave_kind)
                  ps -= (a.Pp[i] * a.wp[a.si[k]]) * vij;
                add_artificial_force(a, k, i, j, f, F, xij, vij, r2, h2, fa);
              }
            if (a.phg[k] != 0. && r2 > 0.)
              add_hourglass_force(a, k, i, j, f, xij, vij, r2, fa, ph);
            fo += fa;
            pv -= fa * vij;
          }
        else
          broken_spring_contact(a, k, i, j, xij, r2, fo, pc);
        a.fout[k] = fo;
      }
    sums.visc[kb]  = pv;
    sums.slw[kb]   = ps;
    sums.cpot[kb]  = pc;
    sums.hgw[kb]   = ph;
    sums.n_new[kb] = nn;
  }

  // Spring damage from the particle damage (a wall particle's own damage
  // does not count) and the new spring factor f of pair k (non-increasing);
  // @p nn counts the springs that break now (pseudo-spring mode).
  template <int dim>
  double
  SPHSolver<dim>::spring_factor_step(const PairArrays   &a,
                                     const std::size_t   k,
                                     const std::uint32_t i,
                                     const std::uint32_t j,
                                     const unsigned char ki,
                                     const unsigned char kj,
                                     const double        r2,
                                     std::uint32_t      &nn) const
  {
    const unsigned char fixed_kind = static_cast<unsigned char>(Kind::fixed);
    // A particle that failed completely (D >= 1) cannot hold a spring,
    // whatever the rule: with the mean rule it would otherwise stay tied to
    // intact neighbours while the material no longer limits its
    // deformation.
    const double Di = a.Dp[i], Dj = a.Dp[j];
    double       D = ki == fixed_kind                          ? Dj :
                     kj == fixed_kind                          ? Di :
                     params.spring_damage == SpringDamage::max ? std::max(Di, Dj) :
                                                                 0.5 * (Di + Dj);
    if ((ki != fixed_kind && Di >= 1.) || (kj != fixed_kind && Dj >= 1.))
      D = std::max(D, params.critical_damage);
    const double f_old = a.pf[k];
    double       f     = f_old;
    if (params.neighbours == Neighbours::pseudo_spring)
      {
        a.pdam[k] = std::max(a.pdam[k], D);
        if (f_old > 0.)
          {
            f = spring_factor_law(a.pdam[k], f_old);
            // A spring whose particles have moved apart beyond the kernel
            // support carries no force (W and its gradient are zero there):
            // the material between them has separated. It breaks for good,
            // as at critical damage; otherwise it would pull again when the
            // two came back within 2h (a crack that heals) and its
            // hourglass term would act at any range.
            if (r2 >= kernel.support() * kernel.support())
              f = 0.;
            nn += (f == 0.);
          }
      }
    else
      {
        a.pdam[k] = D;
        f         = spring_factor_law(D, 1.);
      }
    return f;
  }

  // Artificial stress and Monaghan's artificial viscosity of an intact
  // pair (F != 0), added to its numerical force @p fa.
  template <int dim>
  void
  SPHSolver<dim>::add_artificial_force(const PairArrays     &a,
                                       const std::size_t     k,
                                       const std::uint32_t   i,
                                       const std::uint32_t   j,
                                       const double          f,
                                       const double          F,
                                       const Tensor<1, dim> &xij,
                                       const Tensor<1, dim> &vij,
                                       const double          r2,
                                       const double          h2,
                                       Tensor<1, dim>       &fa) const
  {
    const bool   as_on = params.artificial_stress;
    const double vx    = vij * xij;
    if (vx < 0. || as_on)
      {
        const double         mm = ks * a.mp[i] * a.mp[j];
        const Tensor<1, dim> g  = F * xij;
        if (as_on)
          {
            const double phi = std::pow(pair_W[k] / w_dx, params.artificial_stress_exponent);
            fa += (f * mm * phi) * ((R[i] + R[j]) * g);
          }
        if (vx < 0.)
          {
            // one division for mu = h vx / (r2 + h2) and 1 / rbar
            const double cbar = 0.5 * (a.cp[i] + a.cp[j]);
            const double rbar = 0.5 * (a.rp[i] + a.rp[j]);
            const double q    = r2 + h2;
            const double inv  = 1. / (q * rbar);
            const double mu   = h * vx * rbar * inv;
            const double Pi   = (-params.alpha * cbar * mu + params.beta * mu * mu) * q * inv;
            fa -= (f * mm * Pi) * g;
          }
      }
  }

  // Hourglass control of an intact pair: gamma = F_bar X_ji - x_ji, its
  // projection on the pair delta = gamma . x_ji / r (limited to 0.1 r),
  // force k delta along x_ij on i, added to @p fa; @p ph its power.
  template <int dim>
  void
  SPHSolver<dim>::add_hourglass_force(const PairArrays     &a,
                                      const std::size_t     k,
                                      const std::uint32_t   i,
                                      const std::uint32_t   j,
                                      const double          f,
                                      const Tensor<1, dim> &xij,
                                      const Tensor<1, dim> &vij,
                                      const double          r2,
                                      Tensor<1, dim>       &fa,
                                      double               &ph) const
  {
    const Tensor<1, dim> gamma = (0.5 * (a.Fp[i] + a.Fp[j])) * a.X0p[k] + xij;
    const double         gx    = std::clamp(gamma * xij, -hg_limit * r2, hg_limit * r2);
    const double         sD    = std::min(a.hgs[i], a.hgs[j]);
    const Tensor<1, dim> fh    = (-f * sD * a.phg[k] * gx / r2) * xij;
    fa += fh;
    ph -= fh * vij;
  }

  // Broken spring: compression-only contact at the current size of the two
  // particles, never farther than where the spring broke (a spring that
  // breaks in a compressed zone must not fire its particles apart). The
  // force goes to @p fo, the penalty potential to @p pc.
  template <int dim>
  void
  SPHSolver<dim>::broken_spring_contact(const PairArrays     &a,
                                        const std::size_t     k,
                                        const std::uint32_t   i,
                                        const std::uint32_t   j,
                                        const Tensor<1, dim> &xij,
                                        const double          r2,
                                        Tensor<1, dim>       &fo,
                                        double               &pc) const
  {
    const double kc = contact_k;
    if (a.pch[k])
      a.rbreak[k] = std::sqrt(r2);
    const double d = std::min(0.5 * contact_distance * (a.sz[i] + a.sz[j]), a.rbreak[k]);
    if (r2 < d * d)
      {
        const double r  = std::sqrt(r2);
        const double dl = d - r;
        if (r > 0.)
          fo = (kc * dl / r) * xij;
        pc += 0.5 * kc * dl * dl;
      }
  }

  // (4) Contact candidates (non-spring pairs within dx): compression-only.
  template <int dim>
  void
  SPHSolver<dim>::compute_candidate_contact(StepSums &sums)
  {
    const double      dc = contact_distance, kc = contact_k;
    const std::size_t ncb = ThreadPool::n_blocks(cand_i.size(), block_size);
    sums.cand_cpot.assign(ncb, 0.);
    team.for_blocks(
      cand_i.size(), block_size,
      [&](std::size_t kb, std::size_t b, std::size_t e) {
        double pc = 0.;
        for (std::size_t k = b; k < e; ++k)
          {
            const Tensor<1, dim> xij = x[cand_i[k]] - x[cand_j[k]];
            const double         r2  = xij.norm_square();
            const double         d   = 0.5 * dc * (psize[cand_i[k]] + psize[cand_j[k]]);
            Tensor<1, dim>       fo;
            if (r2 < d * d)
              {
                const double r  = std::sqrt(r2);
                const double dl = d - r;
                if (r > 0.)
                  fo = (kc * dl / r) * xij;
                pc += 0.5 * kc * dl * dl;
              }
            cand_force[k] = fo;
          }
        sums.cand_cpot[kb] = pc;
      },
      cheap_per_thread);
  }

  // (5) Per particle: gather the pair forces, check for faults. A free
  // particle without intact springs (debris) that leaves the domain bounds
  // is removed: it becomes fixed at rest, its kinetic and internal energy go
  // to "eroded". Anything else outside the bounds is a fault.
  template <int dim>
  void
  SPHSolver<dim>::gather_forces()
  {
    const std::size_t                       nb = ThreadPool::n_blocks(n_particles(), block_size);
    std::vector<std::array<double, 2>>      eroded_block(nb, {{0., 0.}});
    std::vector<std::uint32_t>              n_lost_block(nb, 0);
    std::vector<std::vector<std::uint32_t>> escaped_block(nb);
    team.for_blocks(n_particles(), block_size, [&](std::size_t kb, std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i)
        {
          Tensor<1, dim> fi;
          bool           intact = false;
          for (std::uint32_t en = inc_offset[i]; en < inc_offset[i + 1]; ++en)
            {
              const std::uint32_t k = inc_entry[en];
              intact                = intact || pair_f[k & index_mask] > 0.;
              if (k & second_bit)
                fi -= pair_force[k & index_mask];
              else
                fi += pair_force[k];
            }
          for (std::uint32_t en = cand_offset[i]; en < cand_offset[i + 1]; ++en)
            {
              const std::uint32_t k = cand_entry[en];
              if (k & second_bit)
                fi -= cand_force[k & index_mask];
              else
                fi += cand_force[k];
            }
          f_total[i] = fi;
          if (kind(i) != Kind::free || !block_fault[kb].empty())
            continue;
          bool out = false;
          for (unsigned int d = 0; d < dim; ++d)
            out = out || !(x[i][d] >= bounds[2 * d] && x[i][d] <= bounds[2 * d + 1]);
          if (out && !intact && finite(x[i]) && finite(v[i]))
            {
              eroded_block[kb][0] +=
                0.5 * m[i] * v[i].norm_square() + m[i] / rho0 * states[i].w_int;
              eroded_block[kb][1] += m[i] / rho0 * states[i].w_p;
              ++n_lost_block[kb];
              kinds[i]   = static_cast<unsigned char>(Kind::fixed);
              v[i]       = Tensor<1, dim>();
              f_total[i] = Tensor<1, dim>();
              continue;
            }
          if (out && finite(fi) && finite(v[i]))
            {
              escaped_block[kb].push_back(std::uint32_t(i)); // a fragment? below
              continue;
            }
          if (!finite(fi) || !finite(v[i]) || out)
            block_fault[kb] =
              internal::concat("sph: particle ", i, " (reference position ", point_text(X[i]), ") ",
                               out ? "left the domain bounds" :
                                     "has a non-finite force or velocity",
                               ": position ", point_text(x[i]), ", velocity ", point_text(v[i]),
                               ", force ", point_text(fi), " at t = ", current_time, " s.");
        }
    });
    for (std::size_t kb = 0; kb < nb; ++kb)
      if (n_lost_block[kb] > 0)
        {
          eroded_energy += eroded_block[kb][0];
          eroded_plastic += eroded_block[kb][1];
          n_lost += n_lost_block[kb];
          x_at_build.clear(); // the lists skip fixed-fixed pairs: rebuild next step
        }
    // Particles with intact springs outside the bounds, in particle order: a
    // fragment is retired, a part still tied to the body is a fault.
    for (std::size_t kb = 0; kb < nb; ++kb)
      for (const std::uint32_t i : escaped_block[kb])
        if (kind(i) == Kind::free && !retire_fragment(i) && block_fault[kb].empty())
          block_fault[kb] = internal::concat(
            "sph: particle ", i, " (reference position ", point_text(X[i]),
            ") left the domain bounds: position ", point_text(x[i]), ", velocity ",
            point_text(v[i]), ", force ", point_text(f_total[i]), " at t = ", current_time,
            " s; its intact springs still tie it to an anchor (a clamp or the FE body), so it is not a fragment.");
  }

  // The particles connected to particle i by intact springs (its piece of
  // the body). If the piece holds no wall particle (a clamp) and no slave
  // (the FE body), and there is such an anchor elsewhere, it is a fragment
  // that has left the beam: retire it (its particles become fixed at rest,
  // their kinetic and internal energy go to "eroded", the fragment is
  // recorded) and return true. A piece that is anchored, or a model without
  // anchors, is not a fragment: false.
  template <int dim>
  bool
  SPHSolver<dim>::retire_fragment(const std::size_t i0)
  {
    const std::size_t          N = n_particles();
    std::vector<unsigned char> in_piece(N, 0);
    std::vector<std::size_t>   stack{i0}, piece;
    in_piece[i0]    = 1;
    bool anchored   = false;
    bool any_anchor = false;
    for (std::size_t i = 0; i < N; ++i)
      any_anchor = any_anchor || (kind(i) == Kind::slave || (kind(i) == Kind::fixed && wall(i)));
    while (!stack.empty())
      {
        const std::size_t i = stack.back();
        stack.pop_back();
        piece.push_back(i);
        anchored = anchored || kind(i) == Kind::slave || (kind(i) == Kind::fixed && wall(i));
        for (std::uint32_t en = inc_offset[i]; en < inc_offset[i + 1]; ++en)
          {
            const std::uint32_t k = inc_entry[en] & index_mask;
            if (!(pair_f[k] > 0.))
              continue;
            const std::size_t j = pair_i[k] == i ? pair_j[k] : pair_i[k];
            if (!in_piece[j])
              {
                in_piece[j] = 1;
                stack.push_back(j);
              }
          }
      }
    if (anchored || !any_anchor)
      return false;
    std::sort(piece.begin(), piece.end()); // sums in particle order
    const Fragment fr      = piece_books(piece);
    double         plastic = 0.;
    for (const std::size_t i : piece)
      {
        if (kind(i) != Kind::free)
          continue;
        plastic += m[i] / rho0 * states[i].w_p;
        kinds[i]   = static_cast<unsigned char>(Kind::fixed);
        v[i]       = Tensor<1, dim>();
        f_total[i] = Tensor<1, dim>();
      }
    eroded_energy += fr.kinetic + fr.internal;
    eroded_plastic += plastic;
    n_lost += fr.points;
    fragments.push_back(fr);
    x_at_build.clear(); // the lists skip fixed-fixed pairs: rebuild next step
    return true;
  }

  // The books of a piece (its free particles, in the order given): mass,
  // momentum, kinetic and internal energy, now.
  template <int dim>
  Fragment
  SPHSolver<dim>::piece_books(const std::vector<std::size_t> &piece) const
  {
    Fragment fr;
    fr.time = current_time;
    for (const std::size_t i : piece)
      {
        if (kind(i) != Kind::free)
          continue;
        fr.mass += m[i];
        for (unsigned int d = 0; d < dim; ++d)
          fr.momentum[d] += m[i] * v[i][d];
        fr.kinetic += 0.5 * m[i] * v[i].norm_square();
        fr.internal += m[i] / rho0 * states[i].w_int;
        ++fr.points;
      }
    return fr;
  }

  template <int dim>
  std::vector<Fragment>
  SPHSolver<dim>::detached_pieces() const
  {
    if (params.neighbours != Neighbours::pseudo_spring)
      return {}; // no springs: no pieces to tell apart
    const std::size_t N      = n_particles();
    const auto        anchor = [&](const std::size_t i) {
      return kind(i) == Kind::slave || (kind(i) == Kind::fixed && wall(i));
    };
    // label: -2 reached from an anchor, -1 not yet, >= 0 the piece.
    std::vector<long long>   label(N, -1);
    std::vector<std::size_t> stack;
    const auto               flood = [&](const long long id, std::vector<std::size_t> *piece) {
      while (!stack.empty())
        {
          const std::size_t i = stack.back();
          stack.pop_back();
          if (piece)
            piece->push_back(i);
          for (std::uint32_t en = inc_offset[i]; en < inc_offset[i + 1]; ++en)
            {
              const std::uint32_t k = inc_entry[en] & index_mask;
              const std::size_t   j = pair_i[k] == i ? pair_j[k] : pair_i[k];
              if (pair_f[k] > 0. && label[j] == -1)
                {
                  label[j] = id;
                  stack.push_back(j);
                }
            }
        }
    };
    for (std::size_t i = 0; i < N; ++i)
      if (anchor(i))
        {
          label[i] = -2;
          stack.push_back(i);
        }
    if (stack.empty())
      return {};
    flood(-2, nullptr);
    std::vector<Fragment> pieces;
    for (std::size_t i0 = 0; i0 < N; ++i0)
      {
        if (label[i0] != -1 || kind(i0) != Kind::free)
          continue;
        const auto               id = static_cast<long long>(pieces.size());
        std::vector<std::size_t> piece;
        label[i0] = id;
        stack.push_back(i0);
        flood(id, &piece);
        std::sort(piece.begin(), piece.end()); // sums in particle order
        pieces.push_back(piece_books(piece));
      }
    return pieces;
  }

  // (6) Striker contact (free particles; serial, in particle order: the
  // striker accumulates its reaction). A particle is a disc (sphere) of
  // radius dx/2: the penalty acts on its point nearest to the striker, so
  // the striker touches the body at its face, as it does the FE nodes.
  template <int dim>
  void
  SPHSolver<dim>::add_striker_contact(Striker *striker)
  {
    if (striker == nullptr || !striker->enabled)
      return;
    const double xs = striker->position[0], ys = striker->position[1], a = striker->half_width;
    const double rc = 0.5 * contact_distance;
    for (std::size_t i = 0; i < n_particles(); ++i)
      {
        if (kind(i) != Kind::free || x[i][1] <= ys - rc || std::abs(x[i][0] - xs) >= a + rc)
          continue;
        Tensor<1, 3> p, n;
        for (unsigned int d = 0; d < dim; ++d)
          p[d] = x[i][d];
        if (striker->signed_distance(p, n) >= rc)
          continue;
        const Tensor<1, 3> fs = striker->contact_force(p - rc * n, m[i]);
        for (unsigned int d = 0; d < dim; ++d)
          f_total[i][d] += fs[d];
      }
  }

  // (7) Bookkeeping: numerical and external work, contact potential,
  // breaks, the first fault of the blocks.
  template <int dim>
  void
  SPHSolver<dim>::update_bookkeeping(const double dt, const StepSums &sums)
  {
    const std::size_t N  = n_particles();
    const std::size_t P  = pair_i.size();
    const std::size_t nb = ThreadPool::n_blocks(N, block_size);
    double            pv = 0., pc = 0.;
    for (const double d : sums.visc)
      pv += d;
    for (const double d : sums.cpot)
      pc += d;
    for (const double d : sums.cand_cpot)
      pc += d;
    viscous_work += dt * pv;
    for (const double d : sums.slw)
      slave_work += dt * d;
    for (const double d : sums.hgw)
      hourglass_work_total += dt * d;
    contact_potential = pc;
    if (geometry.velocity_patch.enabled)
      {
        std::vector<double> pw(nb, 0.);
        team.for_blocks(
          N, block_size,
          [&](std::size_t kb, std::size_t b, std::size_t e) {
            double acc = 0.;
            for (std::size_t i = b; i < e; ++i)
              if (is_prescribed[i] && kind(i) == Kind::free)
                acc -= f_total[i] * v[i];
            pw[kb] = acc;
          },
          cheap_per_thread);
        for (const double d : pw)
          external_work += dt * d;
      }
    if (params.neighbours == Neighbours::pseudo_spring)
      for (std::size_t kb = 0; kb < sums.n_new.size(); ++kb)
        if (sums.n_new[kb] > 0)
          for (std::size_t k = kb * block_size; k < std::min(P, (kb + 1) * block_size); ++k)
            if (pair_changed[k] && pair_f[k] == 0.)
              {
                broken.push_back({pair_i[k], pair_j[k], current_time,
                                  pair_damage[k] >= params.critical_damage ? 1u : 0u, 0u});
                ++broken_count[pair_i[k]];
                ++broken_count[pair_j[k]];
                if (first_break < 0.)
                  first_break = current_time;
              }
    for (const auto &msg : block_fault)
      if (!msg.empty())
        {
          fault_message = msg;
          break;
        }
  }

  template <int dim>
  double
  SPHSolver<dim>::critical_time_step() const
  {
    const std::size_t   nb = ThreadPool::n_blocks(n_particles(), block_size);
    std::vector<double> dtb(nb, std::numeric_limits<double>::infinity());
    team.for_blocks(
      n_particles(), block_size,
      [&](std::size_t kb, std::size_t b, std::size_t e) {
        double d = std::numeric_limits<double>::infinity();
        for (std::size_t i = b; i < e; ++i)
          if (kind(i) == Kind::free)
            d = std::min(d, h / (c[i] + v[i].norm()));
        dtb[kb] = d;
      },
      cheap_per_thread);
    return *std::min_element(dtb.begin(), dtb.end());
  }

  // =================================================================
  // Results
  // =================================================================

  template <int dim>
  EnergyReport
  SPHSolver<dim>::energies() const
  {
    const std::size_t                  nb = ThreadPool::n_blocks(n_particles(), block_size);
    std::vector<std::array<double, 3>> part(nb, {{0., 0., 0.}});
    team.for_blocks(
      n_particles(), block_size,
      [&](std::size_t kb, std::size_t b, std::size_t e) {
        std::array<double, 3> s = {{0., 0., 0.}};
        for (std::size_t i = b; i < e; ++i)
          if (kind(i) == Kind::free)
            {
              s[0] += 0.5 * m[i] * v[i].norm_square();
              s[1] += m[i] / rho0 * states[i].w_int;
              s[2] += m[i] / rho0 * states[i].w_p;
            }
          else if (kind(i) == Kind::fixed && is_wall[i] && params.wall_stress)
            {
              // Stress work of the wall particles (they carry stress, v = 0).
              s[1] += m[i] / rho0 * states[i].w_int;
              s[2] += m[i] / rho0 * states[i].w_p;
            }
        part[kb] = s;
      },
      cheap_per_thread);
    EnergyReport r;
    for (const auto &s : part)
      r.kinetic += s[0], r.internal += s[1], r.plastic += s[2];
    r.viscous       = viscous_work;
    r.eroded        = eroded_energy;
    r.external      = external_work;
    r.plastic_total = r.plastic + eroded_plastic;
    return r;
  }

  template <int dim>
  Tensor<1, dim>
  SPHSolver<dim>::momentum() const
  {
    Tensor<1, dim> p;
    for (std::size_t i = 0; i < n_particles(); ++i)
      if (kind(i) == Kind::free)
        p += m[i] * v[i];
    return p;
  }

  template <int dim>
  double
  SPHSolver<dim>::total_mass() const
  {
    double s = 0.;
    for (std::size_t i = 0; i < n_particles(); ++i)
      if (kind(i) == Kind::free)
        s += m[i];
    return s;
  }

  template <int dim>
  std::array<Tensor<1, dim>, 2>
  SPHSolver<dim>::clamp_reactions() const
  {
    std::array<Tensor<1, dim>, 2> r;
    for (std::size_t i = 0; i < n_particles(); ++i)
      if (kind(i) == Kind::fixed)
        r[X[i][0] < 0. ? 0 : 1] -= f_total[i];
    return r;
  }

  template <int dim>
  std::vector<Point<dim>>
  SPHSolver<dim>::broken_spring_positions() const
  {
    std::vector<Point<dim>> p;
    p.reserve(broken.size());
    for (const auto &s : broken)
      p.emplace_back(0.5 * (x[s.i] + x[s.j]));
    return p;
  }

  template <int dim>
  std::vector<Point<dim>>
  SPHSolver<dim>::broken_spring_reference_positions() const
  {
    std::vector<Point<dim>> p;
    p.reserve(broken.size());
    for (const auto &s : broken)
      p.emplace_back(0.5 * (X[s.i] + X[s.j]));
    return p;
  }

  template <int dim>
  std::vector<double>
  SPHSolver<dim>::broken_spring_times() const
  {
    std::vector<double> t;
    t.reserve(broken.size());
    for (const auto &s : broken)
      t.push_back(s.time);
    return t;
  }

  template <int dim>
  double
  SPHSolver<dim>::max_damage() const
  {
    double d = 0.;
    for (std::size_t i = 0; i < n_particles(); ++i)
      if (kind(i) == Kind::free)
        d = std::max(d, particle_damage(i));
    return d;
  }

  template <int dim>
  double
  SPHSolver<dim>::max_plastic_strain() const
  {
    double d = 0.;
    for (std::size_t i = 0; i < n_particles(); ++i)
      if (kind(i) == Kind::free)
        d = std::max(d, states[i].eps_p);
    return d;
  }

  template class SPHSolver<2>;
  template class SPHSolver<3>;
} // namespace hybeam
