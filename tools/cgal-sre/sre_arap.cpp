// CGAL's Surface_mesh_deformation on one scene, for comparing Cactus's solver with it
// (a benchmark/development tool; see README.md beside this file).
//
//   sre_arap MESH.off CONSTRAINTS.txt ITERATIONS ALPHA OUT.txt
//            [--algorithm sre|arap|rims] [--no-per-iteration]
//
// MESH.off is read into a CGAL::Surface_mesh in the file's vertex order (checked against
// a plain parse of the file's vertex block). Every vertex is in the region of interest,
// in index order. CONSTRAINTS.txt has one control vertex per line:
//   s <idx>               static: kept at its rest position
//   h <idx> <x> <y> <z>   handle: moved to the target position (x, y, z)
// (blank lines and lines starting with '#' are ignored). Then set_sre_arap_alpha(ALPHA)
// (SRE_ARAP only), preprocess() (timed), the targets, and deform(ITERATIONS, 0.0):
// tolerance 0, so exactly ITERATIONS iterations and no energy evaluation (timed).
// Unless --no-per-iteration, the same run is repeated after reset() as deform(1, 0.0)
// in a loop, each call timed; its median is printed only when the loop's positions are
// bitwise those of the single call.
//
// OUT.txt: a header line, one line "x y z" per vertex (%.17g) in the file's order, and
// a footer line:
//   # sre_arap algorithm A alpha F vertices N faces M iterations K setup_ms S preprocess_ms P
//   ...
//   # ms_per_iteration T total_ms U median_ms_per_iteration V per_iteration_bitwise B
// (V is nan and B is 0 when the loop was not run or did not give the same bits.)
//
// Iterations start from the rest shape with every rotation the identity, so CGAL's
// first iteration is the naive Laplacian solve (a global step with identity rotations)
// and its local step comes after each global step.

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_deformation.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

typedef CGAL::Simple_cartesian<double> Kernel;
typedef Kernel::Point_3 Point;
typedef CGAL::Surface_mesh<Point> Mesh;
typedef Mesh::Vertex_index Vertex;

namespace {

[[noreturn]] void fail(const std::string& msg) {
  std::fprintf(stderr, "sre_arap: %s\n", msg.c_str());
  std::exit(1);
}

void usage() {
  std::fprintf(stderr,
               "usage: sre_arap MESH.off CONSTRAINTS.txt ITERATIONS ALPHA OUT.txt "
               "[--algorithm sre|arap|rims] [--no-per-iteration]\n");
  std::exit(2);
}

double now_ms() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

struct Control {
  bool handle;
  std::size_t vertex;
  Point target;
};

std::vector<Control> read_constraints(const std::string& path, std::size_t n) {
  std::ifstream in(path);
  if (!in) fail("cannot open " + path);
  std::vector<Control> out;
  std::vector<char> seen(n, 0);
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ls(line);
    std::string kind;
    if (!(ls >> kind) || kind[0] == '#') continue;
    auto bad = [&](const std::string& why) {
      fail(path + ":" + std::to_string(lineno) + ": " + why);
    };
    long long idx = -1;
    if (!(ls >> idx)) bad("expected a vertex index");
    if (idx < 0 || static_cast<std::size_t>(idx) >= n)
      bad("vertex " + std::to_string(idx) + " is outside 0.." + std::to_string(n - 1));
    if (seen[idx]) bad("vertex " + std::to_string(idx) + " is listed twice");
    seen[idx] = 1;
    if (kind == "s") {
      out.push_back({false, static_cast<std::size_t>(idx), Point()});
    } else if (kind == "h") {
      double x, y, z;
      if (!(ls >> x >> y >> z)) bad("expected 'h <idx> <x> <y> <z>'");
      out.push_back({true, static_cast<std::size_t>(idx), Point(x, y, z)});
    } else {
      bad("unknown line kind '" + kind + "' (expected s or h)");
    }
  }
  return out;
}

// The vertex block of a plain OFF file, parsed independently of CGAL (to check that the
// Surface_mesh kept the file's vertex order). Returns false when the file is not a
// plain "OFF" (then the check is skipped).
bool plain_off_vertices(const std::string& path, std::vector<Point>& pts) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  std::ostringstream all;
  while (std::getline(in, line)) {
    std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    all << line << '\n';
  }
  std::istringstream ts(all.str());
  std::string magic;
  if (!(ts >> magic) || magic != "OFF") return false;
  std::size_t nv, nf, ne;
  if (!(ts >> nv >> nf >> ne)) return false;
  pts.clear();
  pts.reserve(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    double x, y, z;
    if (!(ts >> x >> y >> z)) return false;
    pts.emplace_back(x, y, z);
  }
  return true;
}

template <CGAL::Deformation_algorithm_tag TAG>
int run(Mesh& mesh, const std::vector<Control>& controls, unsigned iterations, double alpha,
        bool per_iteration, const char* algorithm, const std::string& out_path) {
  typedef CGAL::Surface_mesh_deformation<Mesh, CGAL::Default, CGAL::Default, TAG> Deformation;
  const std::size_t n = mesh.number_of_vertices();

  double t0 = now_ms();
  Deformation deform(mesh);  // weights of every halfedge (and SRE's total area)
  double setup_ms = now_ms() - t0;

  // Every vertex in the region of interest, in index order.
  for (std::size_t i = 0; i < n; ++i) deform.insert_roi_vertex(Vertex(static_cast<Mesh::size_type>(i)));
  for (const Control& c : controls)
    deform.insert_control_vertex(Vertex(static_cast<Mesh::size_type>(c.vertex)));
  deform.set_sre_arap_alpha(alpha);

  t0 = now_ms();
  bool ok = deform.preprocess();
  double preprocess_ms = now_ms() - t0;
  if (!ok) fail("preprocess() failed (the system is singular: a component without a control vertex, or zero weights)");

  auto set_targets = [&]() {
    for (const Control& c : controls)
      if (c.handle) deform.set_target_position(Vertex(static_cast<Mesh::size_type>(c.vertex)), c.target);
  };
  set_targets();

  t0 = now_ms();
  deform.deform(iterations, 0.0);
  double total_ms = now_ms() - t0;

  std::vector<Point> result(n);
  for (std::size_t i = 0; i < n; ++i) result[i] = mesh.point(Vertex(static_cast<Mesh::size_type>(i)));

  double median = std::nan("");
  int bitwise = 0;
  if (per_iteration && iterations > 0) {
    deform.reset();  // rest positions, identity rotations (the factorization is kept)
    set_targets();
    std::vector<double> times;
    times.reserve(iterations);
    for (unsigned k = 0; k < iterations; ++k) {
      double s = now_ms();
      deform.deform(1, 0.0);
      times.push_back(now_ms() - s);
    }
    bitwise = 1;
    for (std::size_t i = 0; i < n && bitwise; ++i) {
      const Point& p = mesh.point(Vertex(static_cast<Mesh::size_type>(i)));
      for (int d = 0; d < 3; ++d)
        if (std::memcmp(&p[d], &result[i][d], sizeof(double)) != 0) bitwise = 0;
    }
    if (bitwise) {
      std::sort(times.begin(), times.end());
      median = times.size() % 2 ? times[times.size() / 2]
                                : 0.5 * (times[times.size() / 2 - 1] + times[times.size() / 2]);
    } else {
      std::fprintf(stderr, "sre_arap: deform(1, 0) x %u differs from deform(%u, 0); no median\n",
                   iterations, iterations);
    }
  }

  FILE* out = std::fopen(out_path.c_str(), "w");
  if (!out) fail("cannot write " + out_path);
  std::fprintf(out,
               "# sre_arap algorithm %s alpha %.17g vertices %zu faces %zu iterations %u "
               "setup_ms %.6f preprocess_ms %.6f\n",
               algorithm, alpha, n, static_cast<std::size_t>(mesh.number_of_faces()), iterations,
               setup_ms, preprocess_ms);
  for (const Point& p : result) std::fprintf(out, "%.17g %.17g %.17g\n", p.x(), p.y(), p.z());
  std::fprintf(out,
               "# ms_per_iteration %.6f total_ms %.6f median_ms_per_iteration %.6f "
               "per_iteration_bitwise %d\n",
               iterations ? total_ms / iterations : 0.0, total_ms, median, bitwise);
  if (std::fclose(out) != 0) fail("cannot write " + out_path);
  std::printf("sre_arap: %s, %zu vertices, %u iterations: preprocess %.1f ms, %.3f ms/iteration (median %.3f)\n",
              algorithm, n, iterations, preprocess_ms, iterations ? total_ms / iterations : 0.0, median);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> pos;
  std::string algorithm = "sre";
  bool per_iteration = true;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--algorithm") {
      if (++i >= argc) usage();
      algorithm = argv[i];
    } else if (a == "--no-per-iteration") {
      per_iteration = false;
    } else if (a.size() > 1 && a[0] == '-' && a[1] == '-') {
      usage();
    } else {
      pos.push_back(a);
    }
  }
  if (pos.size() != 5) usage();
  const std::string mesh_path = pos[0], cons_path = pos[1], out_path = pos[4];
  char* end = nullptr;
  long iterations = std::strtol(pos[2].c_str(), &end, 10);
  if (*end || iterations < 0) fail("ITERATIONS must be a whole number >= 0, not " + pos[2]);
  double alpha = std::strtod(pos[3].c_str(), &end);
  if (*end || !std::isfinite(alpha) || alpha < 0) fail("ALPHA must be a finite number >= 0, not " + pos[3]);

  Mesh mesh;
  {
    std::ifstream in(mesh_path);
    if (!in) fail("cannot open " + mesh_path);
    if (!CGAL::IO::read_OFF(in, mesh) || mesh.is_empty())
      fail("CGAL cannot read " + mesh_path +
           " as a Surface_mesh (not an OFF file, or not a two-manifold: a non-manifold edge or "
           "vertex, or inconsistently oriented faces)");
  }
  if (!CGAL::is_triangle_mesh(mesh)) fail(mesh_path + " has faces that are not triangles");
  const std::size_t n = mesh.number_of_vertices();
  {
    std::vector<Point> file_pts;
    if (plain_off_vertices(mesh_path, file_pts)) {
      if (file_pts.size() != n)
        fail("CGAL read " + std::to_string(n) + " vertices, the file has " +
             std::to_string(file_pts.size()));
      for (std::size_t i = 0; i < n; ++i)
        if (mesh.point(Vertex(static_cast<Mesh::size_type>(i))) != file_pts[i])
          fail("CGAL's vertex " + std::to_string(i) + " is not the file's vertex " + std::to_string(i));
    }
  }
  for (Vertex v : mesh.vertices())
    if (mesh.is_isolated(v))
      fail("vertex " + std::to_string(static_cast<std::size_t>(v)) +
           " is in no face (CGAL's deformation needs every ROI vertex in a face)");

  std::vector<Control> controls = read_constraints(cons_path, n);
  if (controls.empty()) fail(cons_path + " has no control vertex");

  unsigned it = static_cast<unsigned>(iterations);
  if (algorithm == "sre")
    return run<CGAL::SRE_ARAP>(mesh, controls, it, alpha, per_iteration, "sre", out_path);
  if (algorithm == "arap")
    return run<CGAL::ORIGINAL_ARAP>(mesh, controls, it, alpha, per_iteration, "arap", out_path);
  if (algorithm == "rims")
    return run<CGAL::SPOKES_AND_RIMS>(mesh, controls, it, alpha, per_iteration, "rims", out_path);
  fail("unknown --algorithm " + algorithm + " (sre, arap or rims)");
}
