#pragma once
// Everything one generate run loads once and every step shares: the scene (world frame) and its ray index, the
// SDF around the point, the views and their renders, the body model, the hypothesis source and the renderer.

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "genzi/body/body_model.h"
#include "genzi/body/vposer.h"
#include "genzi/core/config.h"
#include "genzi/core/image.h"
#include "genzi/imagine/hypothesis.h"
#include "genzi/nn/clip_scorer.h"
#include "genzi/nn/sd_inpaint_pipeline.h"
#include "genzi/pipeline/generate.h"
#include "genzi/pose2d/estimator.h"
#include "genzi/render/renderer.h"
#include "genzi/render/settings.h"
#include "genzi/scene/mesh.h"
#include "genzi/scene/ray_index.h"
#include "genzi/scene/sdf.h"
#include "genzi/scene/sdf_torch.h"
#include "genzi/views/view_set.h"

namespace genzi::pipeline {

struct RunContext {
  const GenerateRequest* request = nullptr;
  Config config = Config::defaults();
  std::unique_ptr<scene::Scene> scene;       // on the heap: the index and the renderer keep references
  std::unique_ptr<scene::RayIndex> index;
  scene::SdfGrid sdf_grid;
  std::unique_ptr<scene::SdfTensor> sdf;
  views::ViewSet views;
  std::vector<Image8> view_images;           // filled by the views step
  std::unique_ptr<body::BodyModel> model;
  std::string body_description;
  std::optional<body::Vposer> vposer;
  std::unique_ptr<imagine::HypothesisSource> source;
  // Real mode: the inpainting pipeline the diffusion source runs, the 2D pose estimator that reads its images,
  // and the CLIP scorer that ranks the fits (each null when not given).
  std::unique_ptr<nn::StableDiffusionInpaint> diffusion;
  std::unique_ptr<pose2d::Estimator> pose;
  std::unique_ptr<nn::ClipScorer> clip;
  std::string clip_prompt;                   // §8.1: prefix + ", " + prompt
  nlohmann::json models = nlohmann::json::object();  // what ran, for run.json: {"sd", "pose", "clip"}
  render::RenderSettings render;
  std::unique_ptr<render::Renderer> renderer;

  const body::Vposer* vposer_ptr() const { return vposer ? &*vposer : nullptr; }
};

// The scene (kBuiltinRoom or a file, scene.unit / scene.up), the point checked by view selection (views.*), the
// SDF (sdf.*), the body (the request's npz or the stand-in), VPoser, and the source: template mode, or with
// request.models.sd_dir the diffusion source plus the pose estimator (required then) and the optional CLIP scorer.
// Throws genzi::Error for bad input.
RunContext load_run_context(const GenerateRequest& request);

// The inputs that identify a run (for run.json and its fingerprint): scene, its digest, prompt, point, body and
// VPoser files with digests, and the digest of the resolved config.
nlohmann::json run_inputs(const GenerateRequest& request);

}  // namespace genzi::pipeline
