#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/tensor.h>

#include <string>

namespace hybeam
{
  /**
   * A rigid striker that translates (no rotation). Its outline in the x-y
   * plane is a rounded rectangle: half-width a, corner radius r <= a, tall
   * enough never to be reached from above. A round nose is a = r = radius
   * (a semicircle), a flat nose has a = width/2 and a small corner radius.
   * In 3D the outline is extruded across the breadth (z).
   *
   * Contact is a penalty on the signed distance: a point at depth delta
   * inside the striker gets the force k delta along the outward normal, the
   * striker the opposite force. The stiffness k is chosen per point from its
   * mass and the critical time step, k = f m (2/dt_crit)^2, with f = 0.2, so
   * the stable time step drops by less than 10% (docs/theory_sph.md, contact).
   * The stored penalty energy k delta^2/2 is the contact energy.
   */
  class Striker
  {
  public:
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    /// @p top_of_body: y of the struck face (the striker starts `gap` above it).
    void
    parse_parameters(dealii::ParameterHandler &prm, double top_of_body);

    bool        enabled        = true;
    double      mass           = 5.;    ///< [kg]
    double      initial_speed  = 8.;    ///< downward (-y) speed at t = 0 [m/s]
    double      half_width     = 0.005; ///< a [m]
    double      corner_radius  = 0.005; ///< r [m]
    double      height_extent  = 0.05;  ///< height of the outline above the nose [m]
    double      gap            = 0.;    ///< initial gap between nose and struck face [m]
    double      penalty_factor = 0.1;   ///< f in k = f m (2/dt_crit)^2
    std::string nose           = "round";

    /// Current state: position of the nose tip (lowest point), velocity,
    /// the force on the striker (from contact, summed this step).
    dealii::Tensor<1, 3> position;
    dealii::Tensor<1, 3> velocity;
    dealii::Tensor<1, 3> force;
    double               contact_energy = 0.;

    /// Set the state at t = 0 (nose at x = x0, y = top + gap, moving down).
    void
           reset(double top_of_body);
    double x0 = 0.; ///< x of the axis [m]

    /**
     * Signed distance of point @p p from the striker outline (negative
     * inside) and the outward unit normal there. Only x and y are used.
     */
    double
    signed_distance(const dealii::Tensor<1, 3> &p, dealii::Tensor<1, 3> &normal) const;

    /**
     * Penalty force on a point of mass @p m at @p p (zero when outside).
     * Adds the reaction to `force` and the penalty energy to the running
     * `contact_energy`; call begin_contact() once per step before.
     */
    dealii::Tensor<1, 3>
    contact_force(const dealii::Tensor<1, 3> &p, double m);
    void
    begin_contact(double dt_crit);

    /// Kinetic energy [J].
    double
    kinetic_energy() const;
    /// Input energy: initial kinetic energy [J].
    double
    initial_kinetic_energy() const;

    /// Velocity Verlet half steps of the rigid body under `force`.
    void
    kick(double half_dt);
    void
    drift(double dt);

    /// Bounding box of the outline in x and y (for output and checks).
    double
    lowest_y() const
    {
      return position[1];
    }

  private:
    double penalty_scale = 0.; ///< (2/dt_crit)^2 f, set by begin_contact
  };
} // namespace hybeam
