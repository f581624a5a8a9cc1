// seat-lab fit-ogden FILE.csv [--terms 1|2|3] [--convention thesis|compression] [--json]
// Fits the Ogden uniaxial model to a compression table (thesis Table A-0-7 form) and prints the
// parameters, R^2 and RMSE next to thesis Table 5-1.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "sim/ogden.hpp"

namespace lab {

std::pair<CLI::App*, Run> add_fit_ogden_command(CLI::App& app) {
  struct Options {
    std::string path;
    int terms = 3;
    std::string convention = "thesis";
    bool json = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("fit-ogden", "fit the Ogden model to a compression CSV");
  cmd->add_option("FILE", options->path, "CSV with columns strain and stress_kPa")->required();
  cmd->add_option("--terms", options->terms, "Ogden terms")->check(CLI::IsMember({1, 2, 3}));
  cmd->add_option("--convention", options->convention,
                  "stretch of a compressive strain e: thesis (lambda = 1 + e, as Table 5-1 was "
                  "fitted) or compression (lambda = 1 - e)")
      ->check(CLI::IsMember({"thesis", "compression"}));
  cmd->add_flag("--json", options->json, "print JSON");
  auto run = [options]() -> int {
    const sim::CompressionTable table = sim::load_compression_csv(options->path);
    const auto convention = options->convention == "thesis" ? sim::StretchConvention::kThesis
                                                            : sim::StretchConvention::kCompression;
    const sim::OgdenFit fit = sim::fit_ogden(table, options->terms, convention);
    const sim::OgdenModel reference = sim::OgdenModel::thesis_foam_gel();
    const double reference_r2 = sim::r_squared(reference, table);
    if (options->json) {
      nlohmann::json out;
      out["file"] = options->path;
      out["points"] = table.strain.size();
      out["skipped_rows"] = table.skipped_rows;
      out["terms"] = options->terms;
      out["convention"] = options->convention;
      for (const auto& t : fit.model.terms)
        out["parameters"].push_back({{"mu_kpa", t.mu_kpa}, {"alpha", t.alpha}});
      out["r_squared"] = fit.r_squared;
      out["rmse_kpa"] = fit.rmse_kpa;
      out["initial_modulus_kpa"] = fit.model.initial_modulus_kpa();
      out["starts"] = fit.starts;
      out["thesis_table_5_1_foam_gel_r_squared_on_this_file"] = reference_r2;
      std::printf("%s\n", out.dump(2).c_str());
      return 0;
    }
    std::printf(
        "Ogden fit, %d term(s), %s stretch convention, %zu points of %s (%d skipped: no "
        "stress)\n",
        options->terms, options->convention.c_str(), table.strain.size(), options->path.c_str(),
        table.skipped_rows);
    std::printf("  %-4s %12s %10s\n", "i", "mu [kPa]", "alpha");
    int i = 1;
    for (const auto& t : fit.model.terms)
      std::printf("  %-4d %12.4f %10.4f\n", i++, t.mu_kpa, t.alpha);
    std::printf("  R^2 = %.5f, RMSE = %.3f kPa, E0 = %.2f kPa (%d starts)\n", fit.r_squared,
                fit.rmse_kpa, fit.model.initial_modulus_kpa(), fit.starts);
    std::printf("Thesis Table 5-1 (PU foam + ballistic gel) on the same data: R^2 = %.5f\n",
                reference_r2);
    return 0;
  };
  return {cmd, run};
}

}  // namespace lab
