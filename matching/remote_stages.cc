// SPDX-License-Identifier: BSD-3-Clause
#include "matching/remote_stages.h"

#include "core/byte_stream.h"
#include "matching/database.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <mutex>
#include <stdexcept>
#include <type_traits>

namespace aat {

static_assert(std::is_trivially_copyable_v<MatchingOptions>,
              "MatchingOptions travel as their bytes");
static_assert(std::is_trivially_copyable_v<FeatureExtractionOptions>,
              "FeatureExtractionOptions travel as their bytes");
static_assert(std::is_trivially_copyable_v<PairMatchStats>);
static_assert(std::is_trivially_copyable_v<Keypoint>);
static_assert(std::is_trivially_copyable_v<FeatureMatch>);

namespace {

void PutFeatures(ByteWriter* w, const FeatureSet& f) {
  w->Put<int32_t>(f.width_px).Put<int32_t>(f.height_px);
  w->PutVector(f.keypoints);
  const cv::Mat d =
      f.descriptors.isContinuous() ? f.descriptors : f.descriptors.clone();
  w->Put<int32_t>(d.rows).Put<int32_t>(d.cols).Put<int32_t>(d.type());
  w->PutRaw(d.data, d.total() * d.elemSize());
}

FeatureSet GetFeatures(ByteReader* r) {
  FeatureSet f;
  f.width_px = r->Get<int32_t>();
  f.height_px = r->Get<int32_t>();
  f.keypoints = r->GetVector<Keypoint>();
  const int rows = r->Get<int32_t>(), cols = r->Get<int32_t>(),
            type = r->Get<int32_t>();
  if (rows < 0 || cols < 0) throw std::runtime_error("bad descriptor size");
  f.descriptors = cv::Mat(rows, cols, type);
  r->GetRaw(f.descriptors.data,
            f.descriptors.total() * f.descriptors.elemSize());
  return f;
}

void PutCamera(ByteWriter* w, const Camera& c) {
  w->Put(c.camera_id).PutString(c.name).Put(c.camera_constant_mm);
  w->PutMatrix(c.principal_point_mm).Put(c.pixel_pitch_mm);
  w->Put<int32_t>(c.width_px).Put<int32_t>(c.height_px);
  w->Put(c.k1).Put(c.k2).Put(c.k3).Put(c.p1).Put(c.p2);
  w->PutMatrix(c.sigma).Put(c.nominal).Put(c.rolling_shutter_readout_s);
}

Camera GetCamera(ByteReader* r) {
  Camera c;
  c.camera_id = r->Get<CameraId>();
  c.name = r->GetString();
  c.camera_constant_mm = r->Get<double>();
  r->GetMatrix(&c.principal_point_mm);
  c.pixel_pitch_mm = r->Get<double>();
  c.width_px = r->Get<int32_t>();
  c.height_px = r->Get<int32_t>();
  c.k1 = r->Get<double>();
  c.k2 = r->Get<double>();
  c.k3 = r->Get<double>();
  c.p1 = r->Get<double>();
  c.p2 = r->Get<double>();
  r->GetMatrix(&c.sigma);
  c.nominal = r->Get<bool>();
  c.rolling_shutter_readout_s = r->Get<double>();
  return c;
}

void PutEo(ByteWriter* w, const ExteriorOrientation& eo) {
  w->PutMatrix(eo.center_in_mapping).PutMatrix(eo.mapping_from_camera);
}

ExteriorOrientation GetEo(ByteReader* r) {
  ExteriorOrientation eo;
  r->GetMatrix(&eo.center_in_mapping);
  r->GetMatrix(&eo.mapping_from_camera);
  return eo;
}

void PutPrior(ByteWriter* w, const EpipolarPrior& p) {
  PutEo(w, p.eo1);
  PutEo(w, p.eo2);
  w->PutMatrix(p.rotation).PutMatrix(p.translation).PutMatrix(p.essential);
  w->Put(p.band_px).Put(p.min_height_m).Put(p.max_height_m);
}

EpipolarPrior GetPrior(ByteReader* r) {
  EpipolarPrior p;
  p.eo1 = GetEo(r);
  p.eo2 = GetEo(r);
  r->GetMatrix(&p.rotation);
  r->GetMatrix(&p.translation);
  r->GetMatrix(&p.essential);
  p.band_px = r->Get<double>();
  p.min_height_m = r->Get<double>();
  p.max_height_m = r->Get<double>();
  return p;
}

// The worker's LRU list of MatchInputs: `id` to the front; true when it was
// held already. The id dropped (if any) goes to *dropped.
bool Touch(std::list<ImageId>* held,
           ImageId id,
           std::optional<ImageId>* dropped) {
  const auto it = std::find(held->begin(), held->end(), id);
  const bool was_held = it != held->end();
  if (was_held) held->erase(it);
  held->push_front(id);
  dropped->reset();
  if (held->size() > MatchInputs::kImagesKept) {
    *dropped = held->back();
    held->pop_back();
  }
  return was_held;
}

class ExtractHandler : public TaskHandler {
 public:
  std::function<std::string()> Accept(const std::string& input) override {
    ByteReader r(input);
    const std::string path = r.GetString();
    const auto options = r.Get<FeatureExtractionOptions>();
    return [path, options] {
      ByteWriter w;
      try {
        const FeatureSet features =
            ExtractFeatures(ReadImageForExtraction(path), options);
        w.Put<bool>(true);
        PutFeatures(&w, features);
      } catch (const std::exception& e) {
        w.Put<bool>(false).PutString(e.what());
      }
      return w.Take();
    };
  }
};

class MatchHandler : public TaskHandler {
 public:
  std::function<std::string()> Accept(const std::string& input) override {
    ByteReader r(input);
    const ImageId ids[2] = {r.Get<ImageId>(), r.Get<ImageId>()};
    const auto options = r.Get<MatchingOptions>();
    std::optional<EpipolarPrior> prior;
    if (r.Get<bool>()) prior = GetPrior(&r);
    std::shared_ptr<Entry> entries[2];
    for (int k = 0; k < 2; ++k) {
      std::optional<ImageId> dropped;
      const bool held = Touch(&held_, ids[k], &dropped);
      if (r.Get<bool>()) {
        auto entry = std::make_shared<Entry>();
        entry->camera = GetCamera(&r);
        entry->features = GetFeatures(&r);
        entries_[ids[k]] = entry;
      } else if (!held || entries_.count(ids[k]) == 0) {
        throw std::runtime_error("image " + std::to_string(ids[k]) +
                                 " neither sent nor held");
      }
      entries[k] = entries_.at(ids[k]);
      if (dropped) entries_.erase(*dropped);
    }
    return [ids0 = ids[0],
            ids1 = ids[1],
            options,
            prior,
            e1 = entries[0],
            e2 = entries[1]] {
      const MatchableImage& m1 = e1->Prepared(ids0, options);
      const MatchableImage& m2 = e2->Prepared(ids1, options);
      cv::theRNG().state = PairSeed(ids0, ids1);
      return EncodePairMatchResult(
          MatchImagePair(m1, m2, prior ? &*prior : nullptr, options));
    };
  }

 private:
  struct Entry {
    Camera camera;
    FeatureSet features;
    std::once_flag once;
    std::shared_ptr<const MatchableImage> prepared;
    const MatchableImage& Prepared(ImageId id, const MatchingOptions& options) {
      std::call_once(once, [&] {
        prepared = PrepareSeeded(id, camera, std::move(features), options);
      });
      return *prepared;
    }
  };
  std::list<ImageId> held_;
  std::map<ImageId, std::shared_ptr<Entry>> entries_;
};

}  // namespace

void AddWorkspaceTasks(TaskRegistry* registry) {
  (*registry)[kExtractTask] = [] { return std::make_unique<ExtractHandler>(); };
  (*registry)[kMatchTask] = [] { return std::make_unique<MatchHandler>(); };
}

std::shared_ptr<const MatchableImage> PrepareSeeded(
    ImageId id,
    const Camera& camera,
    FeatureSet features,
    const MatchingOptions& options) {
  // FLANN draws from std::rand where it randomises (the single kd-tree of
  // the default index does not; randomised kd-trees also shuffle from
  // std::random_device, which no seed reaches): seeded per image, one image
  // at a time.
  static std::mutex index_mutex;
  std::lock_guard<std::mutex> index_lock(index_mutex);
  std::srand(static_cast<unsigned>(id));
  return std::make_shared<const MatchableImage>(
      PrepareForMatching(id, camera, std::move(features), options));
}

uint64_t PairSeed(ImageId id1, ImageId id2) {
  return 0x9E3779B97F4A7C15ull ^
         static_cast<uint64_t>(Database::PairId(id1, id2));
}

std::string EncodeExtractInput(const std::string& image_path,
                               const FeatureExtractionOptions& options) {
  return ByteWriter().PutString(image_path).Put(options).Take();
}

ExtractOutput DecodeExtractOutput(const std::string& output) {
  ByteReader r(output);
  ExtractOutput out;
  if (r.Get<bool>()) {
    out.features = GetFeatures(&r);
  } else {
    out.error = r.GetString();
  }
  return out;
}

std::optional<std::string> MatchInputs::Encode(
    int worker,
    ImageId id1,
    ImageId id2,
    const Camera& camera1,
    const Camera& camera2,
    const EpipolarPrior* prior,
    const MatchingOptions& options,
    const std::function<std::optional<FeatureSet>(ImageId)>& features,
    bool* missing) {
  std::list<ImageId>& held = held_.at(worker);
  const ImageId ids[2] = {id1, id2};
  const Camera* cameras[2] = {&camera1, &camera2};
  // The features of the images the worker lacks, read before the record
  // changes (an image without features: the pair is not sent).
  std::optional<FeatureSet> sent[2];
  for (int k = 0; k < 2; ++k) {
    if (std::find(held.begin(), held.end(), ids[k]) != held.end()) continue;
    if (k == 1 && ids[1] == ids[0]) continue;
    sent[k] = features(ids[k]);
    if (!sent[k]) {
      *missing = true;
      return std::nullopt;
    }
  }
  *missing = false;
  ByteWriter w;
  w.Put(id1).Put(id2).Put(options).Put<bool>(prior != nullptr);
  if (prior) PutPrior(&w, *prior);
  for (int k = 0; k < 2; ++k) {
    std::optional<ImageId> dropped;
    Touch(&held, ids[k], &dropped);
    w.Put<bool>(sent[k].has_value());
    if (sent[k]) {
      PutCamera(&w, *cameras[k]);
      PutFeatures(&w, *sent[k]);
    }
  }
  return w.Take();
}

std::string EncodePairMatchResult(const PairMatchResult& result) {
  ByteWriter w;
  w.Put(result.success).PutVector(result.putative);
  const TwoViewGeometry& g = result.geometry;
  w.Put(g.config).PutMatrix(g.essential).PutMatrix(g.fundamental);
  w.PutMatrix(g.homography).PutMatrix(g.qvec).PutMatrix(g.tvec);
  w.PutVector(g.inlier_matches);
  w.Put(result.stats).Put(result.guided).Put(result.exhaustive);
  w.Put(result.guided_search_seconds).Put(result.guided_verify_seconds);
  w.Put(result.exhaustive_search_seconds).Put(result.exhaustive_verify_seconds);
  return w.Take();
}

PairMatchResult DecodeMatchOutput(const std::string& output) {
  ByteReader r(output);
  PairMatchResult result;
  result.success = r.Get<bool>();
  result.putative = r.GetVector<FeatureMatch>();
  TwoViewGeometry& g = result.geometry;
  g.config = r.Get<TwoViewConfig>();
  r.GetMatrix(&g.essential);
  r.GetMatrix(&g.fundamental);
  r.GetMatrix(&g.homography);
  r.GetMatrix(&g.qvec);
  r.GetMatrix(&g.tvec);
  g.inlier_matches = r.GetVector<FeatureMatch>();
  result.stats = r.Get<PairMatchStats>();
  result.guided = r.Get<bool>();
  result.exhaustive = r.Get<bool>();
  result.guided_search_seconds = r.Get<double>();
  result.guided_verify_seconds = r.Get<double>();
  result.exhaustive_search_seconds = r.Get<double>();
  result.exhaustive_verify_seconds = r.Get<double>();
  return result;
}

std::string EncodeFeatureSet(const FeatureSet& features) {
  ByteWriter w;
  PutFeatures(&w, features);
  return w.Take();
}

FeatureSet DecodeFeatureSet(const std::string& bytes) {
  ByteReader r(bytes);
  return GetFeatures(&r);
}

std::string EncodeCamera(const Camera& camera) {
  ByteWriter w;
  PutCamera(&w, camera);
  return w.Take();
}

Camera DecodeCamera(const std::string& bytes) {
  ByteReader r(bytes);
  return GetCamera(&r);
}

}  // namespace aat
