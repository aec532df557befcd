// vlrr scene render | perception eval | perception detect.
#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <iostream>

#include "participants/cli/commands.hpp"
#include "participants/lib/scene/scene.hpp"
#include "participants/lib/perception/command.hpp"
#include "participants/lib/perception/eval.hpp"
#include "participants/lib/perception/render.hpp"

namespace vlrr::cli {

namespace {

perception::RenderOptions render_options(const std::string& file) {
  if (file.empty()) return {};
  return load_config_file<perception::RenderOptions>(file);
}

void write_image(const std::string& path, const cv::Mat& img) {
  if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write image " + path);
}

}  // namespace

void add_perception_commands(CLI::App& app, Context& ctx) {
  struct Args {
    std::vector<std::string> scenes;
    std::string out, image, command, camera, render_file, annotated;
    uint64_t seed = 1;
    int seeds = 0;
    bool json = false, variations = false;
  };
  auto a = std::make_shared<Args>();

  CLI::App* scene = app.add_subcommand("scene", "scene files");
  scene->require_subcommand(1);
  CLI::App* render = scene->add_subcommand("render", "the synthetic top-down photo of a scene");
  render->add_option("--scene", a->scenes, "scene file")->required()->expected(1);
  render->add_option("--out", a->out, "image file to write (.png, .jpg)")->required();
  render->add_option("--seed", a->seed, "seed of texture, light, noise and object shapes");
  render->add_option("--render-config", a->render_file, "RenderOptions YAML (lighting, noise, distractors)");
  render->callback([&ctx, a] {
    guarded<perception::CommandError, perception::ImageError>(ctx, "vlrr scene render", [&] {
      const Scene s = load_scene(a->scenes.front());
      write_image(a->out, perception::render_scene(s, render_options(a->render_file), a->seed));
      std::cout << "wrote " << a->out << "\n";
      return 0;
    });
  });

  // The random scenes of `vlrr bench mission --random N --seed S` are seeds S .. S+N-1.
  CLI::App* rnd = scene->add_subcommand("random", "a random scene as YAML (bench mission --random's scene of a seed)");
  rnd->add_option("--seed", a->seed, "seed (bench mission --random N --seed S flies S .. S+N-1)");
  rnd->add_option("--out", a->out, "file to write (default: stdout)");
  rnd->callback([&ctx, a] {
    guarded(ctx, "vlrr scene random", [&] {
      Scene s = random_scene(RandomSceneOptions{}, a->seed);
      s.name = "random-seed" + std::to_string(a->seed);
      const std::string text = dump_config(s) + "\n";
      if (a->out.empty()) {
        std::cout << text;
      } else {
        std::ofstream f(a->out);
        if (!(f << text)) throw std::runtime_error("cannot write " + a->out);
        std::cout << "wrote " << a->out << "\n";
      }
      return 0;
    });
  });

  CLI::App* per = app.add_subcommand("perception", "targets and obstacles from a photo and a sentence");
  per->require_subcommand(1);
  CLI::App* eval = per->add_subcommand("eval", "the paper's Tables I/II for scenes: ground truth vs detection");
  eval->add_option("--scene", a->scenes, "scene files")->required();
  eval->add_option("--seed", a->seed, "render seed");
  eval->add_option("--render-config", a->render_file, "RenderOptions YAML");
  eval->add_option("--seeds", a->seeds, "sweep: render each scene with N seeds from --seed on, report the worst")
      ->check(CLI::PositiveNumber);
  eval->add_flag("--variations", a->variations, "sweep: vary floor, lighting, noise, blur and distractors per seed");
  eval->add_flag("--json", a->json, "one JSON object on stdout");
  eval->callback([&ctx, a] {
    guarded<perception::CommandError, perception::ImageError>(ctx, "vlrr perception eval", [&] {
      std::vector<perception::SceneEval> rows;
      perception::EvalOptions o;
      o.seed = a->seed;
      o.render = render_options(a->render_file);
      if (a->seeds > 0 || a->variations) {
        const perception::SweepOptions sw{std::max(1, a->seeds), a->seed, a->variations};
        std::vector<perception::SceneSweep> sweeps;
        for (const auto& f : a->scenes) sweeps.push_back(perception::sweep_scene(load_scene(f), o, sw));
        if (a->json) std::cout << perception::sweep_to_json(sweeps).dump() << std::endl;
        else std::cout << perception::sweep_table(sweeps);
        return 0;
      }
      for (const auto& f : a->scenes) rows.push_back(perception::evaluate_scene(load_scene(f), o));
      if (a->json) std::cout << perception::eval_to_json(rows).dump() << std::endl;
      else std::cout << perception::eval_table(rows);
      return 0;
    });
  });

  CLI::App* det = per->add_subcommand("detect", "run perception on your own photo and write an annotated copy");
  det->add_option("--image", a->image, "the top-down photo")->required();
  det->add_option("--command", a->command, "the operator's sentence")->required();
  det->add_option("--camera", a->camera, "camera YAML (width_px, height_px, height_m, diagonal_fov_deg, ...)")
      ->required();
  det->add_option("--annotated", a->annotated, "where to write the annotated copy (default: <image>.annotated.png)");
  det->add_flag("--json", a->json, "one JSON object on stdout");
  det->callback([&ctx, a] {
    guarded<perception::CommandError, perception::ImageError>(ctx, "vlrr perception detect", [&] {
      const perception::PinholeCamera cam(load_config_file<perception::CameraParams>(a->camera));
      const cv::Mat img = perception::load_image(a->image);
      const auto task = perception::interpret_command(a->command);
      const auto dets = perception::detect(img, cam, task);
      const std::string out = a->annotated.empty() ? a->image + ".annotated.png" : a->annotated;
      write_image(out, perception::annotate(img, dets));
      nlohmann::json j = {{"targets", nlohmann::json::array()}, {"obstacles", nlohmann::json::array()}};
      for (const auto& d : dets)
        j[d.role == "obstacle" ? "obstacles" : "targets"].push_back(
            {{"label", d.label}, {"p_W", {d.p_W.x(), d.p_W.y()}}, {"uv_px", {d.uv_px.x(), d.uv_px.y()}},
             {"confidence", d.confidence}});
      if (a->json) {
        std::cout << j.dump() << std::endl;
      } else {
        for (const auto& d : dets)
          std::printf("%-8s %-28s x %7.3f  y %7.3f m   (u %6.1f, v %6.1f px)  conf %.2f\n", d.role.c_str(),
                      d.label.c_str(), d.p_W.x(), d.p_W.y(), d.uv_px.x(), d.uv_px.y(), d.confidence);
        std::cout << "annotated: " << out << "\n";
      }
      return 0;
    });
  });
}

}  // namespace vlrr::cli
