#include "pbdwood/io/vtk_writer.hpp"

#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataWriter.h>

#include <fstream>
#include <stdexcept>

#include "pbdwood/solver/group_strain.hpp"

namespace pbdwood {

namespace {

vtkNew<vtkDoubleArray> make_array(const char* name, int components, int tuples) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(tuples);
  return a;
}

}  // namespace

void write_vtp(const std::filesystem::path& file, const Model& model) {
  const Particles& p = model.particles;
  const int n = p.size();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(n);
  vtkNew<vtkCellArray> verts;
  for (vtkIdType i = 0; i < n; ++i) {
    points->SetPoint(i, p.x(0, i), p.x(1, i), p.x(2, i));
    verts->InsertNextCell(1, &i);
  }
  vtkNew<vtkCellArray> lines;
  for (const Rod& rod : model.rods.rods) {
    lines->InsertNextCell(rod.count);
    for (int k = 0; k < rod.count; ++k) lines->InsertCellPoint(model.rods.chain[rod.first + k]);
  }

  auto displacement = make_array("displacement", 3, n);
  auto velocity = make_array("velocity", 3, n);
  auto strain = make_array("strain_fibre_frame", 6, n);
  auto stress = make_array("stress_fibre_frame", 6, n);
  auto inv_mass = make_array("inverse_mass", 1, n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d u = p.x.col(i) - p.rest_x.col(i);
    displacement->SetTuple3(i, u.x(), u.y(), u.z());
    velocity->SetTuple3(i, p.v(0, i), p.v(1, i), p.v(2, i));
    inv_mass->SetValue(i, p.inv_mass[i]);
  }
  // Strain and stress of each particle's own group, Voigt [L,R,T,RT,LT,LR] (engineering shear).
  const wood::Matrix6d C = model.material.elastic.stiffness();
  for (int g = 0; g < model.groups.size(); ++g) {
    const wood::Vector6d e = group_strain(model, g);
    const wood::Vector6d s = C * e;
    strain->SetTuple(model.groups.centre[g], e.data());
    stress->SetTuple(model.groups.centre[g], s.data());
  }
  if (model.groups.size() == 0) {
    strain->Fill(0.0);
    stress->Fill(0.0);
  }

  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetVerts(verts);
  poly->SetLines(lines);
  for (vtkDoubleArray* a :
       {displacement.Get(), velocity.Get(), strain.Get(), stress.Get(), inv_mass.Get()})
    poly->GetPointData()->AddArray(a);

  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetFileName(file.string().c_str());
  writer->SetInputData(poly);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToNone();  // raw binary: larger files, no zlib time in the loop
  if (writer->Write() != 1)
    throw std::runtime_error(file.string() + ": VTK could not write the file");
}

void PvdSeries::write(const std::filesystem::path& file) const {
  std::ofstream out(file);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  out.precision(12);
  for (const Entry& e : m_entries)
    out << "    <DataSet timestep=\"" << e.time << "\" part=\"0\" file=\"" << e.file << "\"/>\n";
  out << "  </Collection>\n</VTKFile>\n";
  if (!out) throw std::runtime_error(file.string() + ": cannot write");
}

}  // namespace pbdwood
