// The FE body's notch flank contact (FlankContact, docs/theory_fem.md,
// "Notch flank contact"): which boundary faces form the flanks, and the
// forces of each step.

#include <deal.II/base/mpi.h>

#include <hybeam/fem/fe_solver.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace hybeam
{
  using namespace dealii;

  // The flanks: the free-surface faces whose reference centre lies inside
  // a notch (below its face, within its width), each on the side of the
  // notch axis its centre lies on. Their nodes and segments are gathered
  // from every rank, so every rank holds the whole contact.
  template <int dim>
  void
  FESolver<dim>::setup_flank_contact()
  {
    flanks = FlankContact();
    flank_local.clear();
    flank_mass.clear();
    flank_energy = 0.;
    if (dim != 2 || !params.flank_contact || geometry.notches.empty())
      return;
    const auto  &part = *u.get_partitioner();
    const double tol  = 1e-9 * (geometry.x_max() - geometry.x_min());
    // Rows of doubles: nodes [key, X0, X1, notch, sides], segments
    // [key a, key b, notch, side, sign] (dof numbers are below 2^53).
    std::vector<double>                  node_rows, segment_rows;
    std::vector<types::global_dof_index> face_dofs(fe->n_dofs_per_face());
    for (const auto &cell : dof_handler.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        for (const auto f : cell->face_indices())
          {
            const auto face = cell->face(f);
            if (!face->at_boundary() || face->boundary_id() != boundary_id::free_surface)
              continue;
            const Point<dim> fc    = face->center();
            int              notch = -1;
            unsigned int     side  = 0;
            for (unsigned int k = 0; k < geometry.notches.size() && notch < 0; ++k)
              {
                const Notch &n    = geometry.notches[k];
                const auto [s, d] = geometry.notch_frame(n, fc[0], fc[1]);
                const bool in_notch =
                  d > tol && d <= n.depth + tol && std::abs(s - n.position) <= 0.5 * n.width + tol;
                if (in_notch)
                  notch = k, side = s < n.position ? 0 : 1;
              }
            if (notch < 0)
              continue;
            // The face's nodes (their x dofs) in order along it.
            face->get_dof_indices(face_dofs);
            const Tensor<1, dim> along = face->vertex(1) - face->vertex(0);
            std::vector<std::pair<double, types::global_dof_index>> nodes;
            for (unsigned int i = 0; i < face_dofs.size(); ++i)
              {
                if (fe->face_system_to_component_index(i).first != 0)
                  continue;
                const auto        g = face_dofs[i];
                const Point<dim> &X = node_X[part.global_to_local(g)];
                nodes.emplace_back((X - face->vertex(0)) * along, g);
                node_rows.insert(node_rows.end(),
                                 {static_cast<double>(g), X[0], X[1], static_cast<double>(notch),
                                  static_cast<double>(1u << side)});
              }
            std::sort(nodes.begin(), nodes.end());
            // The outward normal points from the cell centre to the face.
            const Tensor<1, dim> out = fc - cell->center();
            for (std::size_t j = 0; j + 1 < nodes.size(); ++j)
              {
                const Point<dim> &A      = node_X[part.global_to_local(nodes[j].second)];
                const Point<dim> &B      = node_X[part.global_to_local(nodes[j + 1].second)];
                const double      turned = -(B[1] - A[1]) * out[0] + (B[0] - A[0]) * out[1];
                segment_rows.insert(segment_rows.end(),
                                    {static_cast<double>(nodes[j].second),
                                     static_cast<double>(nodes[j + 1].second),
                                     static_cast<double>(notch), static_cast<double>(side),
                                     turned > 0. ? 1. : -1.});
              }
          }
      }
    // Every node once, with the sides of all its faces (a V root has both).
    std::map<std::uint64_t, FlankContact::Node> by_key;
    for (const auto &rows : Utilities::MPI::all_gather(comm, node_rows))
      for (std::size_t r = 0; r + 5 <= rows.size(); r += 5)
        {
          FlankContact::Node &n = by_key[static_cast<std::uint64_t>(rows[r])];
          n.key                 = static_cast<std::uint64_t>(rows[r]);
          n.X                   = {{rows[r + 1], rows[r + 2]}};
          n.notch               = static_cast<unsigned int>(rows[r + 3]);
          n.sides |= static_cast<unsigned int>(rows[r + 4]);
        }
    std::vector<FlankContact::Segment> segments;
    for (const auto &rows : Utilities::MPI::all_gather(comm, segment_rows))
      for (std::size_t r = 0; r + 5 <= rows.size(); r += 5)
        {
          FlankContact::Segment s;
          s.a     = static_cast<std::uint64_t>(rows[r]);
          s.b     = static_cast<std::uint64_t>(rows[r + 1]);
          s.notch = static_cast<unsigned int>(rows[r + 2]);
          s.side  = static_cast<unsigned int>(rows[r + 3]);
          s.sign  = rows[r + 4];
          segments.push_back(s);
        }
    std::vector<FlankContact::Node> nodes;
    for (const auto &[key, n] : by_key)
      nodes.push_back(n);
    flanks.set(std::move(nodes), segments);
    // The owner of each node, and the masses (one owner each: the sum is exact).
    const std::size_t   n = flanks.n_nodes();
    std::vector<double> m(n, 0.);
    flank_local.assign(n, numbers::invalid_unsigned_int);
    for (std::size_t i = 0; i < n; ++i)
      if (part.in_local_range(flanks.node(i).key))
        {
          flank_local[i] = part.global_to_local(flanks.node(i).key);
          m[i]           = mass.local_element(flank_local[i]);
        }
    flank_mass.assign(n, 0.);
    Utilities::MPI::sum(m, comm, flank_mass);
  }

  template <int dim>
  void
  FESolver<dim>::flank_contact_forces()
  {
    if (flanks.empty())
      return;
    const std::size_t   n = flanks.n_nodes();
    std::vector<double> mine(2 * n, 0.), all(2 * n, 0.);
    for (std::size_t i = 0; i < n; ++i)
      if (flank_local[i] != numbers::invalid_unsigned_int)
        for (unsigned int d = 0; d < 2; ++d)
          {
            const unsigned int loc = flank_local[i];
            mine[2 * i + d]        = node_X[loc][d] + u.local_element(node_dofs[loc][d]);
          }
    Utilities::MPI::sum(mine, comm, all); // one owner per node: exact
    std::vector<std::array<double, 2>> x(n), f;
    for (std::size_t i = 0; i < n; ++i)
      x[i] = {{all[2 * i], all[2 * i + 1]}};
    flank_energy = flanks.forces(x, flank_mass, flank_scale, f);
    for (std::size_t i = 0; i < n; ++i)
      if (flank_local[i] != numbers::invalid_unsigned_int)
        for (unsigned int d = 0; d < 2; ++d)
          f_ext.local_element(node_dofs[flank_local[i]][d]) += f[i][d];
  }

  template void
  FESolver<2>::setup_flank_contact();
  template void
  FESolver<3>::setup_flank_contact();
  template void
  FESolver<2>::flank_contact_forces();
  template void
  FESolver<3>::flank_contact_forces();
} // namespace hybeam
