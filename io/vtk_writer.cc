#include <hybeam/core/exceptions.h>
#include <hybeam/io/run_folder.h>
#include <hybeam/io/vtk_writer.h>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace hybeam
{
  namespace
  {
    vtkSmartPointer<vtkDoubleArray>
    make_array(const FieldArray &f)
    {
      auto a = vtkSmartPointer<vtkDoubleArray>::New();
      a->SetName(f.name.c_str());
      a->SetNumberOfComponents(static_cast<int>(f.n_components));
      const vtkIdType n = static_cast<vtkIdType>(f.values.size() / f.n_components);
      a->SetNumberOfTuples(n);
      for (vtkIdType i = 0; i < n; ++i)
        for (unsigned int c = 0; c < f.n_components; ++c)
          a->SetComponent(i, static_cast<int>(c), f.values[i * f.n_components + c]);
      return a;
    }

    vtkSmartPointer<vtkPoints>
    make_points(const std::vector<std::array<double, 3>> &pts)
    {
      auto points = vtkSmartPointer<vtkPoints>::New();
      points->SetDataTypeToDouble();
      points->SetNumberOfPoints(static_cast<vtkIdType>(pts.size()));
      for (std::size_t i = 0; i < pts.size(); ++i)
        points->SetPoint(static_cast<vtkIdType>(i), pts[i].data());
      return points;
    }

    void
    add_time(vtkDataObject *obj, const double time)
    {
      vtkNew<vtkDoubleArray> t;
      t->SetName("TimeValue");
      t->SetNumberOfTuples(1);
      t->SetValue(0, time);
      obj->GetFieldData()->AddArray(t);
    }

    template <typename Writer>
    void
    write_with(Writer *writer, const std::string &file_name)
    {
      writer->SetDataModeToBinary();
      writer->SetCompressorTypeToZLib();
      // VTK writes into memory and the file is written here: when VTK's own
      // write to a file fails (disk full), it deletes a pointer that it never
      // set (VTK 9.2, vtkXMLUnstructuredDataWriter::WriteAPiece in binary
      // inline mode: DeletePositionArrays), which crashes or corrupts the
      // heap (found by AddressSanitizer in robustness.disk_full).
      writer->WriteToOutputStringOn();
      const bool encoded = writer->Write() == 1 && writer->GetErrorCode() == 0;
      HYBEAM_CHECK_INPUT(encoded, "cannot write '", file_name,
                         "' (disk full or folder not writable?).");
      // Through an exclusively created temporary file and a rename.
      write_file_atomically(file_name, writer->GetOutputString());
    }
  } // namespace

  void
  write_vtu(const std::string &file_name, const GridView &grid, const double time)
  {
    vtkNew<vtkUnstructuredGrid> ug;
    ug->SetPoints(make_points(grid.points));
    vtkNew<vtkIdTypeArray> offsets, conn;
    offsets->SetNumberOfTuples(static_cast<vtkIdType>(grid.offsets.size() + 1));
    offsets->SetValue(0, 0);
    for (std::size_t i = 0; i < grid.offsets.size(); ++i)
      offsets->SetValue(static_cast<vtkIdType>(i + 1), grid.offsets[i]);
    conn->SetNumberOfTuples(static_cast<vtkIdType>(grid.connectivity.size()));
    for (std::size_t i = 0; i < grid.connectivity.size(); ++i)
      conn->SetValue(static_cast<vtkIdType>(i), grid.connectivity[i]);
    vtkNew<vtkCellArray> cells;
    cells->SetData(offsets, conn);
    vtkNew<vtkUnsignedCharArray> types;
    types->SetNumberOfTuples(static_cast<vtkIdType>(grid.types.size()));
    for (std::size_t i = 0; i < grid.types.size(); ++i)
      types->SetValue(static_cast<vtkIdType>(i), grid.types[i]);
    ug->SetCells(types, cells);
    for (const auto &f : grid.point_data)
      ug->GetPointData()->AddArray(make_array(f));
    for (const auto &f : grid.cell_data)
      ug->GetCellData()->AddArray(make_array(f));
    add_time(ug, time);
    vtkNew<vtkXMLUnstructuredGridWriter> writer;
    writer->SetInputData(ug);
    write_with(writer.Get(), file_name);
  }

  void
  write_vtp(const std::string &file_name, const PolyView &poly, const double time)
  {
    vtkNew<vtkPolyData> pd;
    pd->SetPoints(make_points(poly.points));
    if (poly.vertices)
      {
        vtkNew<vtkCellArray> verts;
        for (std::size_t i = 0; i < poly.points.size(); ++i)
          {
            const vtkIdType id = static_cast<vtkIdType>(i);
            verts->InsertNextCell(1, &id);
          }
        pd->SetVerts(verts);
      }
    if (!poly.lines.empty())
      {
        vtkNew<vtkCellArray> lines;
        for (const auto &l : poly.lines)
          {
            const vtkIdType ids[2] = {static_cast<vtkIdType>(l[0]), static_cast<vtkIdType>(l[1])};
            lines->InsertNextCell(2, ids);
          }
        pd->SetLines(lines);
      }
    if (!poly.polygons.empty())
      {
        vtkNew<vtkCellArray> polys;
        for (const auto &p : poly.polygons)
          {
            std::vector<vtkIdType> ids(p.begin(), p.end());
            polys->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
          }
        pd->SetPolys(polys);
      }
    for (const auto &f : poly.point_data)
      pd->GetPointData()->AddArray(make_array(f));
    for (const auto &f : poly.cell_data)
      pd->GetCellData()->AddArray(make_array(f));
    add_time(pd, time);
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetInputData(pd);
    write_with(writer.Get(), file_name);
  }

  void
  write_vtm(const std::string &file_name, const std::vector<Block> &blocks, const double time)
  {
    std::ostringstream s;
    s << std::setprecision(17);
    s << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"vtkMultiBlockDataSet\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
      << "  <vtkMultiBlockDataSet>\n";
    unsigned int index = 0;
    for (const auto &b : blocks)
      {
        s << "    <Block index=\"" << index++ << "\" name=\"" << b.name << "\">\n";
        for (unsigned int i = 0; i < b.files.size(); ++i)
          s << "      <DataSet index=\"" << i << "\" name=\"" << b.name
            << (b.files.size() > 1 ? "-" + std::to_string(i) : "") << "\" file=\"" << b.files[i]
            << "\"/>\n";
        s << "    </Block>\n";
      }
    s << "  </vtkMultiBlockDataSet>\n"
      << "  <FieldData>\n"
      << "    <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">"
      << time << "</DataArray>\n"
      << "  </FieldData>\n"
      << "</VTKFile>\n";
    write_file_atomically(file_name, s.str());
  }

  PvdSeries::PvdSeries(const std::string &file_name)
    : file(file_name)
  {}

  void
  PvdSeries::load_until(const double time)
  {
    list.clear();
    std::ifstream in(file);
    std::string   line;
    while (std::getline(in, line))
      {
        const auto t0 = line.find("timestep=\"");
        const auto f0 = line.find("file=\"");
        if (t0 == std::string::npos || f0 == std::string::npos)
          continue;
        const double t  = std::stod(line.substr(t0 + 10));
        const auto   f1 = line.find('"', f0 + 6);
        if (t <= time * (1 + 1e-12) + 1e-300)
          list.emplace_back(t, line.substr(f0 + 6, f1 - f0 - 6));
      }
    write();
  }

  void
  PvdSeries::add(const double time, const std::string &relative_file)
  {
    list.emplace_back(time, relative_file);
    write();
  }

  void
  PvdSeries::write() const
  {
    std::ostringstream s;
    s << std::setprecision(17);
    s << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "  <Collection>\n";
    for (const auto &e : list)
      s << "    <DataSet timestep=\"" << e.first << "\" group=\"\" part=\"0\" file=\"" << e.second
        << "\"/>\n";
    s << "  </Collection>\n"
      << "</VTKFile>\n";
    write_file_atomically(file, s.str());
  }
} // namespace hybeam
