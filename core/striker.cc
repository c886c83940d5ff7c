#include <hybeam/core/exceptions.h>
#include <hybeam/core/parameters.h>
#include <hybeam/core/striker.h>

#include <algorithm>
#include <cmath>

namespace hybeam
{
  void
  Striker::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("striker");
    {
      prm.declare_entry("enabled", "true", dealii::Patterns::Bool(),
                        "Whether a rigid striker hits the body.");
      prm::declare_positive(prm, "mass", 5., "kg",
                            "Striker mass (the whole striker; in 2D the model has "
                            "the breadth as its thickness).");
      prm::declare_real(prm, "velocity", 8., 0., 1e4, "m/s",
                        "Impact speed at t = 0, downward (-y).");
      prm::declare_selection(prm, "nose", "round", {"round", "flat"},
                             "Nose shape: round (semicircle of the given radius, "
                             "a cylinder across the breadth in 3D) or flat (width "
                             "given, corners rounded with the corner radius).");
      prm::declare_positive(prm, "radius", 0.005, "m", "Round nose: radius.");
      prm::declare_positive(prm, "width", 0.01, "m", "Flat nose: width.");
      prm::declare_positive(prm, "corner radius", 0.0005, "m",
                            "Flat nose: radius of the rounded corners (at most half the width).");
      prm::declare_real(prm, "position", 0., -1e3, 1e3, "m",
                        "x of the striker axis (0 = midspan).");
      prm::declare_real(prm, "gap", 0., 0., 1e3, "m",
                        "Initial gap between the nose and the struck face.");
      prm::declare_real(prm, "penalty factor", 0.1, 1e-6, 0.23, "",
                        "f in the contact stiffness k = f m (2/dt_crit)^2 of a point of "
                        "mass m, dt_crit the stability limit of the body it touches: the "
                        "contact raises the highest frequency by at most a factor "
                        "sqrt(1 + f), so a step of F dt_crit stays stable while "
                        "F^2 (1 + f) < 1 (F = 0.9: f < 0.23; F = 0.8, the FE default: f < 0.56).");
    }
    prm.leave_subsection();
  }

  void
  Striker::parse_parameters(dealii::ParameterHandler &prm, const double top_of_body)
  {
    prm.enter_subsection("striker");
    {
      enabled       = prm.get_bool("enabled");
      mass          = prm::get_positive(prm, "mass", "striker/mass");
      initial_speed = prm.get_double("velocity");
      nose          = prm.get("nose");
      if (nose == "round")
        {
          half_width    = prm::get_positive(prm, "radius", "striker/radius");
          corner_radius = half_width;
        }
      else
        {
          half_width    = 0.5 * prm::get_positive(prm, "width", "striker/width");
          corner_radius = prm::get_positive(prm, "corner radius", "striker/corner radius");
          HYBEAM_CHECK_INPUT(corner_radius <= half_width, "striker/corner radius = ", corner_radius,
                             " m is more than half of striker/width = ", 2 * half_width,
                             " m; allowed: corner radius <= width/2.");
        }
      x0             = prm.get_double("position");
      gap            = prm.get_double("gap");
      penalty_factor = prm.get_double("penalty factor");
      height_extent  = std::max(10. * half_width, 4. * top_of_body);
    }
    prm.leave_subsection();
    reset(top_of_body);
  }

  void
  Striker::reset(const double top_of_body)
  {
    position       = dealii::Tensor<1, 3>();
    position[0]    = x0;
    position[1]    = top_of_body + gap;
    velocity       = dealii::Tensor<1, 3>();
    velocity[1]    = -initial_speed;
    force          = dealii::Tensor<1, 3>();
    contact_energy = 0.;
  }

  double
  Striker::signed_distance(const dealii::Tensor<1, 3> &p, dealii::Tensor<1, 3> &normal) const
  {
    // Rounded box centred at c with half extents (a, b), corner radius r:
    // sd = sd_box(q, (a - r, b - r)) - r.
    const double a  = half_width;
    const double b  = 0.5 * height_extent;
    const double r  = corner_radius;
    const double cx = position[0];
    const double cy = position[1] + b;
    const double qx = p[0] - cx;
    const double qy = p[1] - cy;
    const double ex = std::abs(qx) - (a - r);
    const double ey = std::abs(qy) - (b - r);
    const double sx = qx < 0 ? -1. : 1.;
    const double sy = qy < 0 ? -1. : 1.;
    normal          = dealii::Tensor<1, 3>();
    if (ex > 0 && ey > 0)
      {
        const double len = std::sqrt(ex * ex + ey * ey);
        normal[0]        = sx * ex / len;
        normal[1]        = sy * ey / len;
        return len - r;
      }
    if (ex > ey)
      {
        normal[0] = sx;
        return ex - r;
      }
    normal[1] = sy;
    return ey - r;
  }

  void
  Striker::begin_contact(const double dt_crit)
  {
    force          = dealii::Tensor<1, 3>();
    contact_energy = 0.;
    penalty_scale  = penalty_factor * 4. / (dt_crit * dt_crit);
  }

  dealii::Tensor<1, 3>
  Striker::contact_force(const dealii::Tensor<1, 3> &p, const double m)
  {
    dealii::Tensor<1, 3> n;
    const double         sd = signed_distance(p, n);
    if (sd >= 0.)
      return dealii::Tensor<1, 3>();
    const double k     = penalty_scale * m;
    const double delta = -sd;
    const auto   f     = (k * delta) * n;
    force -= f;
    contact_energy += 0.5 * k * delta * delta;
    return f;
  }

  double
  Striker::kinetic_energy() const
  {
    return 0.5 * mass * (velocity * velocity);
  }

  double
  Striker::initial_kinetic_energy() const
  {
    return 0.5 * mass * initial_speed * initial_speed;
  }

  void
  Striker::kick(const double half_dt)
  {
    velocity += (half_dt / mass) * force;
  }

  void
  Striker::drift(const double dt)
  {
    position += dt * velocity;
  }
} // namespace hybeam
