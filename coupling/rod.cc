#include <deal.II/base/mpi.h>

#include <hybeam/coupling/model.h>
#include <hybeam/coupling/rod.h>
#include <hybeam/io/json.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hybeam
{
  namespace
  {
    // Running extremes of the shape, reduced over the ranks at the end.
    struct Extremes
    {
      double y_min      = std::numeric_limits<double>::max();
      double y_max      = std::numeric_limits<double>::lowest();
      double r_face     = 0.; ///< largest distance from the axis on the impact face
      double eps_p      = 0.;
      double eps_p_cell = 0.; ///< largest cell average
      double T          = 0.;

      void
      add_point(const double y, const double r, const bool on_face)
      {
        y_min = std::min(y_min, y);
        y_max = std::max(y_max, y);
        if (on_face)
          r_face = std::max(r_face, r);
      }
      void
      add_state(const MaterialPointState &s)
      {
        eps_p = std::max(eps_p, s.eps_p);
        T     = std::max(T, s.temperature);
      }
    };
  } // namespace

  template <int dim>
  RodShape
  measure_rod(const Model<dim> &model)
  {
    const Geometry &g = model.geometry;
    const double    R = g.rod_radius, L = g.rod_length;
    const double    tol = 1e-9 * L;
    Extremes        e;
    double          pad  = 0.; // half the particle spacing
    MPI_Comm        comm = MPI_COMM_WORLD;
    if (model.fe)
      {
        const auto &fe = *model.fe;
        const auto &u  = fe.displacement();
        comm           = fe.get_triangulation().get_communicator();
        const auto n_n = fe.n_dofs_per_cell() / dim;
        for (std::size_t c = 0; c < fe.cell_data().size(); ++c)
          {
            const unsigned int *dofs = fe.cell_dof_indices(c);
            for (unsigned int n = 0; n < n_n; ++n)
              {
                const auto &X    = fe.node_position(dofs[n * dim]);
                double      x[3] = {0., 0., R};
                for (unsigned int d = 0; d < dim; ++d)
                  x[d] = X[d] + u.local_element(dofs[n * dim + d]);
                e.add_point(x[1], std::hypot(x[0], x[2] - R), X[1] >= L - tol);
              }
            double sum = 0.;
            for (const auto &s : fe.cell_data()[c].states)
              e.add_state(s), sum += s.eps_p;
            if (!fe.cell_data()[c].states.empty())
              e.eps_p_cell = std::max(e.eps_p_cell, sum / fe.cell_data()[c].states.size());
          }
      }
    if (model.sph)
      {
        const auto &sph = *model.sph;
        pad             = 0.5 * sph.lattice_spacing(1);
        double y_top    = std::numeric_limits<double>::lowest();
        for (std::size_t i = 0; i < sph.n_particles(); ++i)
          y_top = std::max(y_top, sph.reference_position(i)[1]);
        for (std::size_t i = 0; i < sph.n_particles(); ++i)
          {
            const auto   p = sph.position(i);
            const double z = dim == 3 ? p[dim - 1] : R;
            e.add_point(p[1], std::hypot(p[0], z - R), sph.reference_position(i)[1] >= y_top - tol);
            e.add_state(sph.state(i));
            e.eps_p_cell = std::max(e.eps_p_cell, sph.state(i).eps_p);
          }
      }
    RodShape s;
    s.length = dealii::Utilities::MPI::max(e.y_max, comm) -
               dealii::Utilities::MPI::min(e.y_min, comm) + 2. * pad;
    s.impact_face_diameter    = 2. * (dealii::Utilities::MPI::max(e.r_face, comm) + pad);
    s.max_plastic_strain      = dealii::Utilities::MPI::max(e.eps_p, comm);
    s.max_temperature         = dealii::Utilities::MPI::max(e.T, comm);
    s.max_cell_plastic_strain = dealii::Utilities::MPI::max(e.eps_p_cell, comm);
    return s;
  }

  nlohmann::ordered_json
  rod_json(const RodShape &shape)
  {
    Json j;
    j["length"]                  = json_number(shape.length);
    j["impact_face_diameter"]    = json_number(shape.impact_face_diameter);
    j["max_plastic_strain"]      = json_number(shape.max_plastic_strain);
    j["max_cell_plastic_strain"] = json_number(shape.max_cell_plastic_strain);
    j["max_temperature"]         = json_number(shape.max_temperature);
    return j;
  }

  template RodShape
  measure_rod(const Model<2> &);
  template RodShape
  measure_rod(const Model<3> &);
} // namespace hybeam
