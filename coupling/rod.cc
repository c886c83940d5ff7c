#include <deal.II/base/mpi.h>

#include <hybeam/coupling/model.h>
#include <hybeam/coupling/rod.h>
#include <hybeam/io/json.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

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
      /// reference level (rounded) -> (sum of current y, count, largest r)
      std::map<long, std::array<double, 3>> levels;

      void
      add_hull_point(const double y_ref, const double y, const double r, const double unit)
      {
        auto &l = levels[std::lround(y_ref / unit)];
        l[0] += y, l[1] += 1., l[2] = std::max(l[2], r);
      }
      double T = 0.;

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
                const double r = std::hypot(x[0], x[2] - R);
                e.add_point(x[1], r, X[1] >= L - tol);
                if (std::abs(std::hypot(X[0], dim == 3 ? X[dim - 1] - R : 0.) - R) < 1e-6 * R)
                  e.add_hull_point(X[1], x[1], r, 1e-6 * L);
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
        double r_out    = 0.; // the outermost ring of the lattice
        for (std::size_t i = 0; i < sph.n_particles(); ++i)
          {
            const auto X = sph.reference_position(i);
            y_top        = std::max(y_top, X[1]);
            r_out        = std::max(r_out, std::hypot(X[0], dim == 3 ? X[dim - 1] - R : 0.));
          }
        for (std::size_t i = 0; i < sph.n_particles(); ++i)
          {
            const auto   p = sph.position(i);
            const double z = dim == 3 ? p[dim - 1] : R;
            const auto   X = sph.reference_position(i);
            const double r = std::hypot(p[0], z - R);
            e.add_point(p[1], r, X[1] >= y_top - tol);
            if (std::hypot(X[0], dim == 3 ? X[dim - 1] - R : 0.) > r_out - pad)
              e.add_hull_point(X[1], p[1], r + pad, 1e-3 * pad);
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
    // The levels of every rank, merged on all (a rank holds some levels).
    std::vector<std::pair<long, std::array<double, 3>>> mine(e.levels.begin(), e.levels.end());
    std::map<long, std::array<double, 3>>               all;
    for (const auto &part : dealii::Utilities::MPI::all_gather(comm, mine))
      for (const auto &[k, l] : part)
        {
          auto &a = all[k];
          a[0] += l[0], a[1] += l[1], a[2] = std::max(a[2], l[2]);
        }
    for (const auto &[k, l] : all)
      s.profile.push_back({{l[0] / l[1], l[2]}});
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
    Json profile                 = Json::array();
    for (const auto &p : shape.profile)
      profile.push_back({json_number(p[0]), json_number(p[1])});
    j["profile"] = profile;
    return j;
  }

  template RodShape
  measure_rod(const Model<2> &);
  template RodShape
  measure_rod(const Model<3> &);
} // namespace hybeam
