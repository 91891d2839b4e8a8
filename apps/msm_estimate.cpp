// msm_estimate: the model's stiffness and damping from a recorded deformation (thesis 4.1.2).
//   msm_estimate --config CONFIG.yaml [--method vision|force] [--distribution N] [--from K]
//                [--steps S] [--displacement DX DY DZ] [--dt DT] [--damping D] [--model-mesh] [--no-reseat]
//                [--out FILE.csv]
// The config's plant (physics msm, its stiffness the truth) is deformed by its tools, each
// moving by DISPLACEMENT over S steps (the thesis's growing deformation), and recorded; the
// model (on the plant's mesh, or with --model-mesh on the config's model mesh, the record seen
// at its nodes) estimates K from K = FROM, twice (the second pass from the first's result),
// D following K by (4.4), or held at --damping D. --no-reseat: the compared nodes move by the
// model alone (StiffnessEstimationOptions::reseat false).
// FILE.csv gets one line per step: pass, step, kx, ky, kz, E (4.1).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "command_line.hpp"

#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/core/check.hpp"
#include "msm/estimation/stiffness_estimation.hpp"
#ifdef MSM_HAVE_PCL
#include "msm/pcl/cloud_tracking.hpp"
#endif

namespace {
void usage(FILE* f) {
  std::fprintf(f,
               "usage: msm_estimate --config CONFIG.yaml [--method vision|force] [--distribution N] [--from K]\n"
               "                    [--steps S] [--displacement DX DY DZ] [--dt DT] [--damping D] [--model-mesh]\n"
               "                    [--no-reseat] [--out FILE.csv]\n"
               "  defaults: vision, y2, from 30 N/m, 320 steps, (0.012, 0.008, -0.015) m, dt 1 ms, D by (4.4)\n"
               "  Exit status: 0 done, 2 bad usage or input (one line naming it), 3 a failure while running.\n");
}
}  // namespace

int main(int argc, char** argv) {
  return msm::app::run("msm_estimate", argc, argv, usage, [](msm::app::CommandLine& a) {
    msm::StiffnessEstimationOptions o;
    const std::string config = a.text("--config"), out = a.text("--out", "");
    o.method = a.text("--method", o.method.c_str());
    o.distribution = a.integer("--distribution", o.distribution, 1, 1000000);
    const double k0 = a.number("--from", 30, 0, INFINITY), dt = a.number("--dt", 1e-3, 0, INFINITY);
    const int steps = a.integer("--steps", 320, 1, 100000000);
    const bool model_mesh = a.flag("--model-mesh");
    o.reseat = !a.flag("--no-reseat");
    const double damping = a.number("--damping", -1, 0, INFINITY);  // not given: D by (4.4) from every new K
    if (damping >= 0) o.damping_rule = false;
    const std::vector<double> dv = a.numbers("--displacement", 3, {0.012, 0.008, -0.015});
    const Eigen::Vector3d displacement(dv[0], dv[1], dv[2]);
    a.done();
#ifdef MSM_HAVE_PCL
    msm::register_pcl_stages();
#endif
    const msm::CellConfig c = msm::load_config(config);
    MSM_CHECK_ARG(c.plant.physics == "msm", "--config: plant.physics is ", c.plant.physics,
                  "; the estimate is checked against an MSM plant's stiffness (physics msm)");
    MSM_CHECK_ARG(k0 > 0 && dt > 0 && steps >= 1, "--from, --dt and --steps must be > 0");
    const msm::Cell cell = msm::build_cell(c);
    std::vector<int> tools;
    for (const std::vector<int>& held : cell.plant_tools) tools.insert(tools.end(), held.begin(), held.end());
    msm::ModelParams truth = c.plant.params;
    truth.dt = dt;
    const msm::Model plant(cell.plant_mesh, truth, tools, cell.plant_fixed);
    const Eigen::Matrix3Xd d = displacement.replicate(1, static_cast<Eigen::Index>(tools.size()));
    msm::DeformationRecord record = msm::record_deformation(plant, msm::ramp_commands(d, steps, dt));
    const msm::Mesh& mesh = model_mesh ? cell.model_mesh : cell.plant_mesh;
    if (model_mesh) record = msm::observe_on(record, cell.plant_mesh, mesh);
    msm::ModelParams start = model_mesh ? c.model.params : c.plant.params;
    start.stiffness.setConstant(k0);
    start.damping = damping >= 0 ? damping : msm::critical_damping(start.mass, k0);
    const msm::StiffnessEstimate first = msm::estimate_stiffness(mesh, start, record, o);
    if (k0 > first.max_stable_stiffness)
      std::printf(
          "note: K from %.3g N/m is unstable at dt = %.3g s: it starts at %.3g N/m (a smaller --dt allows more)\n", k0,
          dt, first.max_stable_stiffness);
    if (!first.identified()) {
      std::string axes;
      for (int a = 0; a < 3; ++a)
        if (first.curvature[a] <= 0) axes += std::string(axes.empty() ? "" : ", ") + "xyz"[a];
      MSM_CHECK_ARG(false, "nothing to estimate K along ", axes, " from: the recorded deformation (--displacement ",
                    displacement.x(), " ", displacement.y(), " ", displacement.z(), ", ", first.free_points,
                    " free node(s) at --distribution ", o.distribution,
                    ") does not stretch the springs along it, and K would be its start (--from ", k0, ")");
    }
    start.stiffness = first.final_stiffness;
    const msm::StiffnessEstimate second = msm::estimate_stiffness(mesh, start, record, o);
    if (!out.empty()) {
      std::ofstream f(out);
      MSM_CHECK_ARG(f.good(), "--out: cannot write '", out, "'");
      f << "pass,step,kx,ky,kz,error\n";
      int pass = 1;
      for (const msm::StiffnessEstimate* e : {&first, &second}) {
        for (size_t t = 0; t < e->stiffness.size(); ++t)
          f << pass << ',' << t << ',' << e->stiffness[t].x() << ',' << e->stiffness[t].y() << ','
            << e->stiffness[t].z() << ',' << e->error[t] << '\n';
        ++pass;
      }
      MSM_CHECK_ARG(f.good(), "--out: writing '", out, "' failed");
    }
    const Eigen::Vector3d k = second.final_stiffness, kp = truth.stiffness;
    std::printf(
        "%s y%d from %.3g N/m on %d nodes (%d free, %d held): pass 1 K = (%.3f, %.3f, %.3f), pass 2 K = "
        "(%.3f, %.3f, %.3f) N/m, D (4.4) = %.4f N s/m; the plant's K = (%.3f, %.3f, %.3f)\n",
        o.method.c_str(), o.distribution, k0, mesh.num_nodes(), first.free_points, first.held_points,
        first.final_stiffness.x(), first.final_stiffness.y(), first.final_stiffness.z(), k.x(), k.y(), k.z(),
        second.damping, kp.x(), kp.y(), kp.z());
    return 0;
  });
}
