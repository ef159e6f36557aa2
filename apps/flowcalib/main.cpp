// flowcalib: the command line. Every error ends as one line on stderr and exit code 1.
#include <malloc.h>

#include <iostream>

#include "commands.hpp"
#include "flowcalib/error.hpp"

namespace {

constexpr const char* kUsage = R"(usage: flowcalib COMMAND ...
  run FILE [--set key.path=value ...] [--out DIR] [--variant NAME] [--shard K/N]
                             run an experiment file and print its tables; with --shard,
                             compute only shard K of N (0 <= K < N) into OUT/cache and stop
  slurm FILE [--set ...] [--variant NAME] [--out DIR] [--shards N] [--cpus-per-task C]
        [--mem M] [--time T] [--partition P] [--account A] [--submit]
                             write OUT/slurm/: an array job of N shards (default 4, 2 CPUs,
                             4G, 24:00:00 each) and a merge job after them; --submit
                             submits both (sbatch) and prints their ids
  detect --model RUN_DIR/VARIANT (--nuscenes ROOT [--version V] [--scene NAME] | --kitti ROOT
         --sequence NN | --points DIR --poses FILE [--extrinsic x,y,z,r,p,y] [--keyframe-every K])
         --out DIR [--threads N] [--set key=value]
                             judge a log with a fitted variant: each scene one drive through
                             the drive stage; writes DIR/timeline.csv and prints the verdict
                             with the estimated correction
  status RUN_DIR             samples done and missing per cache and shard, rate and ETA
  validate FILE [--set key.path=value ...]
                             check an experiment file (keys, types, plugins) without running it
  flow SRC DST --plugin NAME [--set key=value ...] --out FLOW
                             scene flow between two point files (.bin, .pcd.bin, .pcd),
                             written as float32 x3 per source point
  compare RUN_DIR... [--out DIR]
                             runs or variants side by side (Markdown; with --out also CSV
                             and LaTeX): accuracy by severity and axes, precision, recall, AUC
  synth --out DIR [--scenes N] [--seconds S] [--seed K] [--misalign R,P,Y] [--set key=value ...]
                             write a synthetic dataset in the nuScenes layout (v1.0-synthetic);
                             --misalign writes calibrated_sensor off by those degrees (vehicle axes)
  picture --out FILE.png [--seed K] [--sweep I]
                             draw one synthetic sweep from above and from the side
  bench synth [--sweeps N] [--threads T] [--out FILE.json]
  bench nuscenes [--dir DIR] [--scenes N] [--out FILE.json]
  bench flow [--plugins P,...] [--pairs N] [--threads T] [--nsfp "k: v"] [--out FILE.json]
  bench train [--samples N] [--threads T] [--params "{k: v}"] [--out FILE.json]
                             the speed figures of docs/BENCHMARKS.md
  sections                   the keys of core's experiment sections, with defaults
  plugins                    list the plugins found on the search path
  plugins describe NAME      the parameters of one plugin
Plugins are searched in the build's and the install's plugin folder, FLOWCALIB_PLUGIN_PATH
(':'-separated) and the experiment's plugin_paths.)";

}  // namespace

int main(int argc, char** argv) {
  // Per-sample clouds and KD-trees are a few MB each: keep them on the heap rather than
  // mapping and unmapping fresh pages for every one (that cost a third of the run in sys).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  const flowcalib::cli::Args args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "-h" || args[0] == "--help") {
    std::cout << kUsage << "\n";
    return args.empty() ? 2 : 0;
  }
  const flowcalib::cli::Args rest(args.begin() + 1, args.end());
  try {
    if (args[0] == "run") return flowcalib::cli::run(rest);
    if (args[0] == "validate") return flowcalib::cli::validate(rest);
    if (args[0] == "slurm") return flowcalib::cli::slurm(rest);
    if (args[0] == "detect") return flowcalib::cli::detect(rest);
    if (args[0] == "status") return flowcalib::cli::status(rest);
    if (args[0] == "plugins") return flowcalib::cli::plugins(rest);
    if (args[0] == "sections") return flowcalib::cli::sections(rest);
    if (args[0] == "flow") return flowcalib::cli::flow(rest);
    if (args[0] == "compare") return flowcalib::cli::compare(rest);
    if (args[0] == "synth") return flowcalib::cli::synth(rest);
    if (args[0] == "picture") return flowcalib::cli::picture(rest);
    if (args[0] == "bench") return flowcalib::cli::bench(rest);
    std::cerr << "flowcalib: unknown command '" << args[0] << "' (run, validate, slurm, status, flow, compare, synth, picture, bench, sections, plugins)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "flowcalib: error: " << e.what() << "\n";
    return 1;
  }
}
