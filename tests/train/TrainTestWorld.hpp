#pragma once
// Synthetic worlds (`lcpr synth` + `lcpr prepare`) for the training tests, generated once per
// build folder and shared by the test processes (ctest runs each test in its own process, maybe
// in parallel: a lock file serialises the generation).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "data/SplitsFile.hpp"
#include "support/TestEnv.hpp"

namespace lcpr::test {

struct TrainWorld {
  std::filesystem::path dataroot;
  std::filesystem::path splits;
};

/// The world `name` made by `synth_args` and `prepare_args` (regenerated when they or the splits
/// format change).
inline TrainWorld trainWorld(const std::string& name, const std::string& synth_args,
                             const std::string& prepare_args) {
  namespace fs = std::filesystem;
  const fs::path root = binaryDir() / "test_train_worlds";
  fs::create_directories(root);
  const fs::path dir = root / name;
  // The splits format is part of the recipe: a world prepared by an older lcpr is made again.
  const std::string recipe = synth_args + "\n" + prepare_args + "\nsplits format_version " +
                             std::to_string(SplitsFile::kFormatVersion) + "\n";
  const int fd = ::open((root / (name + ".lock")).c_str(), O_CREAT | O_RDWR, 0644);
  if (fd < 0 || ::flock(fd, LOCK_EX) != 0) throw std::runtime_error("cannot lock the test world " + name);
  const fs::path marker = dir / "recipe.txt";
  if (!fs::exists(marker) || readText(marker) != recipe) {
    fs::remove_all(dir);
    const CommandResult s =
        runLcpr("synth --quiet --out " + shellQuote((dir / "world").string()) + " " + synth_args);
    const CommandResult p =
        runLcpr("prepare --trains --dataroot " + shellQuote((dir / "world").string()) + " --out " +
                shellQuote((dir / "splits.json").string()) + " " + prepare_args);
    if (s.exit_code != 0 || p.exit_code != 0) {
      ::close(fd);
      throw std::runtime_error("cannot make the test world " + name + ":\n" + s.output + p.output);
    }
    writeText(marker, recipe);
  }
  ::close(fd);
  return {dir / "world", dir / "splits.json"};
}

/// A small world for the mechanics of training (resume, data parallel, file formats): 49
/// database frames, 15 training queries, no validation query.
inline TrainWorld smallWorld() {
  return trainWorld("small",
                    "--seed 5 --locations synth-city-a --logs 4 --scenes 1 --frames 16 --image-size 36x64 "
                    "--city-size 300 --span-days 100 --threads 2",
                    "--location synth-city-a --train-days 110");
}

/// A world to learn in: 87 database frames, 37 training and 18 validation queries, two of the
/// five drives at night (the untrained network's hard cases).
inline TrainWorld learningWorld() {
  return trainWorld("learning",
                    "--seed 2 --locations synth-city-a --logs 5 --scenes 2 --frames 16 --image-size 36x64 "
                    "--city-size 500 --night-every 2 --threads 2",
                    "--location synth-city-a --train-days 110 --val-fraction 0.5");
}

/// `lcpr train` arguments at the tests' reduced resolution, one LibTorch thread (a shared CI
/// machine: OpenMP threads that spin on busy cores are many times slower), into `out`.
inline std::string trainArgs(const TrainWorld& w, const std::filesystem::path& out,
                             const std::string& extra) {
  return "train --dataroot " + shellQuote(w.dataroot.string()) + " --splits " +
         shellQuote(w.splits.string()) + " --out " + shellQuote(out.string()) +
         " --image-size 32x64 --range-size 8x96 --threads 1 --loader-threads 1 " + extra;
}

}  // namespace lcpr::test
