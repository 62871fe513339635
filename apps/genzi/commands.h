#pragma once
// One registration function per subcommand (each in its cmd_*.cpp); main.cpp calls them all.
namespace CLI {
class App;
}

void add_scene_command(CLI::App& app);  // genzi scene info
void add_views_command(CLI::App& app);  // genzi views
void add_body_command(CLI::App& app);   // genzi body info | pose | standin
void add_sdf_command(CLI::App& app);    // genzi sdf
void add_fit_command(CLI::App& app);    // genzi fit
void add_bench_command(CLI::App& app);  // genzi bench lift
void add_generate_command(CLI::App& app);  // genzi generate
void add_demo_command(CLI::App& app);      // genzi demo
void add_models_command(CLI::App& app);    // genzi models check
void add_inpaint_command(CLI::App& app);   // genzi inpaint
void add_clip_score_command(CLI::App& app);  // genzi clip-score
void add_pose2d_command(CLI::App& app);     // genzi pose2d
