// Parameters of the SPH side: subsection "sph" of a case
// (docs/theory_sph.md). Every length is in metres.

#include <hybeam/core/exceptions.h>
#include <hybeam/core/parameters.h>
#include <hybeam/sph/sph_solver.h>

#include <cmath>

namespace hybeam
{
  namespace sph
  {
    KernelType
    kernel_type_from_string(const std::string &name)
    {
      if (name == "cubic spline")
        return KernelType::cubic_spline;
      if (name == "wendland c2")
        return KernelType::wendland_c2;
      throw InputError("sph/kernel = '" + name +
                       "' is not known; allowed: cubic spline, wendland c2.");
    }

    std::string
    to_string(const KernelType k)
    {
      return k == KernelType::cubic_spline ? "cubic spline" : "wendland c2";
    }
  } // namespace sph

  template <int dim>
  void
  SPHSolver<dim>::Parameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using dealii::Patterns::Bool;
    using dealii::Patterns::Integer;
    prm.enter_subsection("sph");
    {
      prm::declare_positive(prm, "particle spacing", 0.0005, "m",
                            "Lattice spacing dx of the particles (square lattice in 2D, "
                            "cubic in 3D). The lattice has round(extent/dx) points per "
                            "direction, so the spacing is adjusted to fit the body exactly.");
      prm::declare_real(prm, "smoothing length factor", 1.3, 0.9, 3., "",
                        "h/dx. 2h must exceed the lattice diagonal (sqrt(2) dx in 2D, "
                        "sqrt(3) dx in 3D) so that every spring lies inside the support.");
      prm::declare_selection(
        prm, "kernel", "cubic spline", {"cubic spline", "wendland c2"},
        "Smoothing kernel, both with support 2h: cubic B-spline or Wendland C2.");
      prm::declare_selection(prm, "neighbours", "pseudo-spring", {"pseudo-spring", "full support"},
                             "pseudo-spring: each particle interacts only with its immediate "
                             "lattice neighbours (8 in 2D, 26 in 3D), a spring per pair, built "
                             "once at t = 0 and never rebuilt. full support: all pairs within "
                             "2h, rebuilt as the particles move (for comparisons; spring "
                             "factors then follow the particle damage without memory).");
      prm.enter_subsection("artificial viscosity");
      {
        prm::declare_real(prm, "alpha", 0.5, 0., 10., "",
                          "Linear Monaghan coefficient (1 for elastic tests, 0.5 for impact).");
        prm::declare_real(prm, "beta", 0.5, 0., 10., "",
                          "Quadratic Monaghan coefficient (1 for elastic tests, 0.5 for impact).");
      }
      prm.leave_subsection();
      prm.enter_subsection("artificial stress");
      {
        prm.declare_entry("enabled", "false", Bool(),
                          "Gray-Monaghan-Swift artificial stress against the tensile instability.");
        prm::declare_real(prm, "epsilon", 0.3, 0., 1., "", "Artificial stress factor epsilon.");
        prm::declare_real(prm, "exponent", 4., 1., 16., "",
                          "Exponent n of (W(r)/W(dx))^n in the artificial stress.");
      }
      prm.leave_subsection();
      prm.enter_subsection("xsph");
      {
        prm.declare_entry("enabled", "false", Bool(),
                          "XSPH velocity smoothing of the particle drift (off by default: it "
                          "smears crack openings).");
        prm::declare_real(prm, "epsilon", 0.5, 0., 1., "", "XSPH factor epsilon.");
      }
      prm.leave_subsection();
      prm::declare_selection(
        prm, "gradient correction", "quadratic at surfaces",
        {"none", "linear", "quadratic at surfaces"},
        "Gradient estimate of the velocity gradient, the continuity equation and (as its "
        "adjoint) the stress term of the momentum equation. linear: Randles-Libersky / "
        "Bonet-Lok, grad W -> B_i^-1 grad W with B_i = sum f_ij V_j grad W_ij (x) (x_j - x_i), "
        "exact for linear fields. quadratic at surfaces: linear inside the body, and at "
        "particles with a one-sided neighbourhood (faces, notch and crack faces) a weighted "
        "least-squares quadratic fit, exact for quadratic fields: with the linear correction "
        "a face particle reads the bending strain as if it sat 0.31 dx nearer the neutral "
        "axis, which makes a 10-layer beam 7% too soft in bending. none: plain kernel "
        "gradients (with only the 8 lattice neighbours the gradient of a linear field is 23% "
        "too small at h = 1.3 dx).");
      prm::declare_real(prm, "correction threshold", 0.05, 1e-6, 1., "",
                        "Eigenvalues of B_i below this fraction of its largest one are "
                        "dropped (pseudo-inverse), e.g. for a particle left with a chain "
                        "of springs.");
      prm::declare_real(prm, "hourglass control", 0.1, 0., 10., "",
                        "c_hg of the hourglass control on the pairs: each pair resists the "
                        "part of its deformation that the deformation gradient of its two "
                        "particles (total Lagrangian, from the pairs and the reference "
                        "positions) does not explain, with a stiffness c_hg E times the "
                        "kernel weight. Zero for every affine motion, so smooth fields feel "
                        "nothing; it removes the odd-even (zero-energy) modes of the "
                        "nearest-neighbour network. 0: off.");
      prm::declare_real(prm, "time step factor", 0.3, 1e-3, 1., "",
                        "Courant number C_sph of the SPH step rule dt = C_sph min h/(c_i + "
                        "|v_i|) over the free particles (Monaghan's rule; 0.3 is the usual "
                        "choice with artificial viscosity).");
      prm.declare_entry("wall stress", "true", Bool(),
                        "Whether the wall (fixed) particles of an SPH-only clamp carry "
                        "stress: true: their stress is updated like a material point held at "
                        "v = 0, so the wall passes the clamping moment on; false: zero stress "
                        "(the wall acts only through the velocity gradient, a compliant clamp).");
      prm.enter_subsection("springs");
      {
        prm::declare_selection(prm, "damage rule", "mean", {"mean", "max"},
                               "Spring damage D_ij from the particle damage: mean (D_i + D_j)/2 "
                               "or max(D_i, D_j).");
        prm::declare_real(prm, "softening window", 0., 0., 1., "",
                          "w: f_ij = min(1, (D_crit - D_ij)/w) once D_ij > D_crit - w "
                          "(w = D_crit = 1 gives f_ij = 1 - D_ij). 0: f_ij = 1 until the "
                          "spring breaks.");
        prm::declare_real(prm, "critical damage", 1., 1e-6, 1., "",
                          "D_crit: a spring with D_ij >= D_crit is broken for ever (f_ij = 0).");
      }
      prm.leave_subsection();
      prm.enter_subsection("contact");
      {
        prm::declare_real(prm, "stiffness factor", 1., 0., 10., "",
                          "Particle-particle contact (pairs without an intact spring closer "
                          "than dx): compression-only penalty k (dx - r), k = factor m c^2/dx^2. "
                          "factor <= 10 keeps the contact below the SPH time-step limit.");
      }
      prm.leave_subsection();
      prm::declare_real(prm, "neighbour skin", 0.3, 0.01, 2., "",
                        "Skin of the neighbour and contact-candidate lists, in units of dx: "
                        "they are rebuilt when a particle has moved more than half of it.");
      prm.declare_entry("wall layers", "3", Integer(1, 10),
                        "SPH-only runs: layers of fixed wall particles on each face of a "
                        "clamp region.");
      prm::declare_real(prm, "domain margin", 0., 0., 1e3, "m",
                        "A particle farther than this outside the bounding box of the body "
                        "is a numerical fault. 0: checks/domain margin times the largest "
                        "extent of the body.");
      prm.declare_entry("threads", "0", Integer(0, 1024),
                        "Threads of the particle and pair loops (0 = all cores, or one "
                        "thread below 512 particles). Results "
                        "do not depend on it.");
    }
    prm.leave_subsection();
  }

  template <int dim>
  void
  SPHSolver<dim>::Parameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("sph");
    {
      dx         = prm::get_positive(prm, "particle spacing", "sph/particle spacing");
      h_over_dx  = prm.get_double("smoothing length factor");
      kernel     = sph::kernel_type_from_string(prm.get("kernel"));
      neighbours = prm.get("neighbours") == "pseudo-spring" ? Neighbours::pseudo_spring :
                                                              Neighbours::full_support;
      prm.enter_subsection("artificial viscosity");
      alpha = prm.get_double("alpha");
      beta  = prm.get_double("beta");
      prm.leave_subsection();
      prm.enter_subsection("artificial stress");
      artificial_stress          = prm.get_bool("enabled");
      artificial_stress_epsilon  = prm.get_double("epsilon");
      artificial_stress_exponent = prm.get_double("exponent");
      prm.leave_subsection();
      prm.enter_subsection("xsph");
      xsph         = prm.get_bool("enabled");
      xsph_epsilon = prm.get_double("epsilon");
      prm.leave_subsection();
      {
        const std::string gc = prm.get("gradient correction");
        gradient_correction  = gc == "none"   ? GradientCorrection::none :
                               gc == "linear" ? GradientCorrection::linear :
                                                GradientCorrection::quadratic_surface;
      }
      correction_threshold = prm.get_double("correction threshold");
      hourglass_control    = prm.get_double("hourglass control");
      time_step_factor     = prm.get_double("time step factor");
      wall_stress          = prm.get_bool("wall stress");
      prm.enter_subsection("springs");
      spring_damage    = prm.get("damage rule") == "mean" ? SpringDamage::mean : SpringDamage::max;
      softening_window = prm.get_double("softening window");
      critical_damage  = prm.get_double("critical damage");
      prm.leave_subsection();
      prm.enter_subsection("contact");
      contact_stiffness = prm.get_double("stiffness factor");
      prm.leave_subsection();
      neighbour_skin = prm.get_double("neighbour skin");
      wall_layers    = prm.get_integer("wall layers");
      domain_margin  = prm.get_double("domain margin");
      threads        = prm.get_integer("threads");
    }
    prm.leave_subsection();

    HYBEAM_CHECK_INPUT(2. * h_over_dx > std::sqrt(double(dim)) * 1.001,
                       "sph/smoothing length factor = ", h_over_dx,
                       ": 2h must exceed the lattice diagonal sqrt(", dim,
                       ") dx so that every spring is inside the kernel support; allowed: > ",
                       0.5 * std::sqrt(double(dim)) * 1.001, ".");
    HYBEAM_CHECK_INPUT(softening_window <= critical_damage,
                       "sph/springs/softening window = ", softening_window,
                       " is larger than sph/springs/critical damage = ", critical_damage,
                       "; allowed: 0 <= window <= critical damage.");
  }

  template struct SPHSolver<2>::Parameters;
  template struct SPHSolver<3>::Parameters;
} // namespace hybeam
