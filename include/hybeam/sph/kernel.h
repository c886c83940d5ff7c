#pragma once

#include <cmath>
#include <string>

namespace hybeam
{
  namespace sph
  {
    /// Smoothing kernels of the SPH side, both with support 2h
    /// (docs/theory_sph.md).
    enum class KernelType
    {
      cubic_spline, ///< cubic B-spline (Monaghan & Lattanzio 1985), the default
      wendland_c2   ///< Wendland C2 (Dehnen & Aly 2012 normalisation)
    };

    KernelType
    kernel_type_from_string(const std::string &name);
    std::string
    to_string(KernelType k);

    /**
     * W(r, h) and its gradient for one smoothing length. The gradient is
     * returned as F(r) = (dW/dr)/r, so that grad_i W_ij = F(r_ij) (x_i - x_j);
     * F is finite at r = 0 for both kernels. q = r/h, support q < 2.
     *
     *  - cubic spline: W = a (1 - 1.5 q^2 + 0.75 q^3) for q < 1,
     *    a 0.25 (2 - q)^3 for 1 <= q < 2; a = 10/(7 pi h^2) (2D), 1/(pi h^3) (3D).
     *  - Wendland C2: W = a (1 - q/2)^4 (2q + 1); a = 7/(4 pi h^2) (2D),
     *    21/(16 pi h^3) (3D).
     */
    class Kernel
    {
    public:
      Kernel() = default;
      Kernel(const KernelType type, const int dim, const double h)
        : type(type)
        , h(h)
        , inv_h(1. / h)
      {
        const double pi = 3.14159265358979323846;
        if (type == KernelType::cubic_spline)
          norm =
            dim == 2 ? 10. / (7. * pi * h * h) : (dim == 3 ? 1. / (pi * h * h * h) : 2. / (3. * h));
        else
          norm = dim == 2 ? 7. / (4. * pi * h * h) :
                            (dim == 3 ? 21. / (16. * pi * h * h * h) : 5. / (8. * h));
      }

      /// Support radius 2h [m].
      double
      support() const
      {
        return 2. * h;
      }
      double
      smoothing_length() const
      {
        return h;
      }

      /// W(r) [1/m^dim].
      double
      value(const double r) const
      {
        const double q = r * inv_h;
        if (q >= 2.)
          return 0.;
        if (type == KernelType::cubic_spline)
          {
            if (q < 1.)
              return norm * (1. - 1.5 * q * q + 0.75 * q * q * q);
            const double t = 2. - q;
            return norm * 0.25 * t * t * t;
          }
        const double t  = 1. - 0.5 * q;
        const double t2 = t * t;
        return norm * t2 * t2 * (2. * q + 1.);
      }

      /// F(r) = (dW/dr)/r [1/m^(dim+2)], <= 0.
      double
      gradient_factor(const double r) const
      {
        const double q = r * inv_h;
        if (q >= 2.)
          return 0.;
        const double s = norm * inv_h * inv_h;
        if (type == KernelType::cubic_spline)
          {
            if (q < 1.)
              return s * (-3. + 2.25 * q);
            const double t = 2. - q;
            return -0.75 * s * t * t / q;
          }
        const double t = 1. - 0.5 * q;
        return -5. * s * t * t * t;
      }

      /// Both at once: W(r) into @p w, F(r) returned.
      double
      evaluate(const double r, double &w) const
      {
        const double q = r * inv_h;
        if (q >= 2.)
          {
            w = 0.;
            return 0.;
          }
        const double s = norm * inv_h * inv_h;
        if (type == KernelType::cubic_spline)
          {
            if (q < 1.)
              {
                w = norm * (1. - 1.5 * q * q + 0.75 * q * q * q);
                return s * (-3. + 2.25 * q);
              }
            const double t = 2. - q;
            w              = norm * 0.25 * t * t * t;
            return -0.75 * s * t * t / q;
          }
        const double t  = 1. - 0.5 * q;
        const double t2 = t * t;
        w               = norm * t2 * t2 * (2. * q + 1.);
        return -5. * s * t2 * t;
      }

    private:
      KernelType type  = KernelType::cubic_spline;
      double     h     = 1.;
      double     inv_h = 1.;
      double     norm  = 1.;
    };
  } // namespace sph
} // namespace hybeam
