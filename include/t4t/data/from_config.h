#pragma once
// Glue from the YAML settings (t4t/core/config.h) to the data pipeline, so the trainer and the
// evaluator build datasets, transforms and loaders the same way.
#include <memory>

#include "t4t/core/config.h"
#include "t4t/data/dataset.h"
#include "t4t/data/loader.h"
#include "t4t/data/transforms.h"

namespace t4t {

// DATASET.* -> reader options for `split`.
DatasetOptions dataset_options(const DatasetConfig& dataset, const std::string& split);
// The dataset of DATASET (or DATASET2) for `split`; throws t4t::Error when DATASET.ROOT is not set.
std::unique_ptr<SegmentationDataset> make_dataset(const DatasetConfig& dataset, const std::string& split);
// DATASET.MEAN / STD.
Normalization normalization(const DatasetConfig& dataset);
// TRAIN.CROP_SIZE, TRAIN.BASE_SIZE, AUG.MIRROR, AUG.CROP (or the dataset's protocol).
TrainTransformOptions train_transform_options(const Config& config);
// Loader settings for training: TRAIN.BATCH_SIZE, SEED, workers = min(DATASET.WORKERS, max_workers).
LoaderOptions train_loader_options(const Config& config, int rank = 0, int world_size = 1, int max_workers = 2);

}  // namespace t4t
