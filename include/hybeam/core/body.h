#pragma once

#include <hybeam/core/energy.h>

#include <iosfwd>
#include <string>

#include <cstdint>

namespace hybeam
{
  class Striker;

  /// A piece of a body cut off from its supports (no intact spring or shared
  /// node ties it to a clamp or to the other body), retired from the model
  /// when it left the domain bounds. Its figures at that moment; its kinetic
  /// and internal energy are booked as eroded (the energy balance closes).
  struct Fragment
  {
    double        time        = 0.;           ///< [s]
    double        mass        = 0.;           ///< [kg] (2D: through the breadth)
    double        momentum[3] = {0., 0., 0.}; ///< [kg m/s]
    double        kinetic     = 0.;           ///< [J]
    double        internal    = 0.;           ///< [J]
    std::uint64_t points      = 0;            ///< particles or cells
  };

  /**
   * One body of the explicit time step: the FE mesh, the SPH particles or
   * the rigid striker. The model (coupling/model.h) advances every body
   * through the same phases of velocity Verlet (central difference), one
   * loop over the bodies per phase:
   *
   *   kick(dt/2, t + dt/2);  drift(dt);  compute_forces(dt, striker);
   *   kick(dt/2, t + dt)
   *
   * The time passed to kick() is the time at which the new velocities
   * hold, so prescribed velocities are evaluated there: the first kick
   * gives the mid-step velocity v(t + dt/2) with which drift() moves the
   * body over [t, t + dt] (the midpoint rule: exact displacements for a
   * linearly ramped velocity), the second the end-of-step velocity
   * (docs/architecture.md, "One time step").
   */
  class Body
  {
  public:
    virtual ~Body() = default;

    /// Short lower-case name for logs, timers and messages ("fem", "sph",
    /// "striker").
    virtual std::string
    name() const = 0;

    /// v += half_dt a, then fixed and prescribed velocities at @p time.
    virtual void
    kick(double half_dt, double time) = 0;
    /// x += dt v.
    virtual void
    drift(double dt) = 0;
    /// Material update over @p dt at the current positions with the
    /// mid-step velocities, then forces and accelerations; contact with
    /// @p striker when it is not nullptr. Records a fault (fault())
    /// instead of throwing for numerical trouble.
    virtual void
    compute_forces(double dt, Striker *striker) = 0;
    /// The largest step this body allows now, with its safety factor
    /// applied [s]; +infinity when it sets no limit.
    virtual double
    stable_time_step() const = 0;

    /// Energies of this body, summed over MPI ranks [J].
    virtual EnergyReport
    energies() const = 0;

    /// The body's time-dependent state, in binary (checkpoints).
    virtual void
    save(std::ostream &out) const = 0;
    /// Read what save() wrote; throws InputError when it does not fit.
    virtual void
    load(std::istream &in) = 0;

    /// Non-empty after compute_forces() when the body met numerical
    /// trouble (NaN, inverted element, failed material update, a point
    /// that left the domain).
    virtual std::string
    fault() const = 0;
    /// Where this rank's first NaN or Inf is; empty when all is finite.
    virtual std::string
    non_finite_location() const = 0;
    /// Tests only: put a NaN into a velocity of a moving point.
    virtual void
    inject_nan() = 0;
  };
} // namespace hybeam
