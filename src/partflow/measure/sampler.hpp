// measure/sampler: everything a run records from its sampling steps, behind
// one entry point. It owns the time series, the distributions and the
// shear-band indicator, and is fed a read-only view of the state; it never
// changes the state and knows nothing of the engine that produced it.
#pragma once

#include <cstdint>
#include <vector>

#include "partflow/box/lees_edwards_box.hpp"
#include "partflow/core/byte_stream.hpp"
#include "partflow/measure/contact_events.hpp"
#include "partflow/measure/distributions.hpp"
#include "partflow/measure/observables.hpp"
#include "partflow/measure/time_series.hpp"
#include "partflow/particles/particle_data.hpp"

namespace partflow {

/// The state at a sampling step, as the sampler sees it.
template <int Dim>
struct SampleView {
  std::int64_t step;
  const InstantSample<Dim>& sample;  // cell averages of this step (Simulation::step)
  const ContactEvents& events;       // contact ends since the previous sample
  const ParticleData<Dim>& particles;
  const LeesEdwardsBox<Dim>& box;
  const std::vector<PairSample<Dim>>& pair_samples;
  const std::vector<std::uint32_t>& first;
  const std::vector<std::uint32_t>& partner;
  std::size_t pairs;
};

template <int Dim>
class Sampler {
 public:
  /// Samples at steps <= warmup_steps go into the series but not into
  /// the averages or the distributions.
  Sampler(const LeesEdwardsBox<Dim>& box, double diameter, int profile_bins, std::size_t particles,
          std::int64_t warmup_steps, double dt, const Scales& scales)
      : distributions_(box, diameter, profile_bins, particles), warmup_steps_(warmup_steps), dt_(dt), scales_(scales) {}

  void take(const SampleView<Dim>& v) {
    const double band = Distributions<Dim>::shear_band_indicator(v.particles, v.box, distributions_.profile_bins());
    append_sample(series_, v.step, v.sample, v.events, static_cast<double>(v.step - last_sample_step_) * dt_,
                  v.particles.size(), band, scales_);
    if (v.step <= warmup_steps_)
      series_.first_averaged_sample = static_cast<std::int64_t>(series_.samples());
    else
      distributions_.add(v.particles, v.box, v.pair_samples, v.first, v.partner, v.pairs, v.events);
    last_sample_step_ = v.step;
  }

  const TimeSeries& series() const { return series_; }
  TimeSeries& series() { return series_; }
  const Distributions<Dim>& distributions() const { return distributions_; }

  void save(ByteWriter& w) const {
    series_.save(w);
    distributions_.save(w);
    w.value(last_sample_step_);
  }
  void load(ByteReader& r) {
    series_.load(r);
    // The columns are created by the first sample, so a damaged name or kind would load and only
    // fail in the summary; the schema is what append_sample writes for any sample.
    if (!series_.names.empty()) {
      TimeSeries schema;
      InstantSample<Dim> any;
      // The one optional column (a pressure-controlled cell): its presence is the loaded series' own.
      any.height_controlled = series_.column("pressure_control.solid_fraction") != nullptr;
      append_sample(schema, 0, any, ContactEvents{}, 1.0, 1, 0.0, scales_);
      if (schema.names != series_.names || schema.kinds != series_.kinds) r.fail("time series columns");
    }
    distributions_.load(r);
    last_sample_step_ = r.value<std::int64_t>();
  }

 private:
  TimeSeries series_;
  Distributions<Dim> distributions_;
  std::int64_t warmup_steps_;
  double dt_;
  Scales scales_;
  std::int64_t last_sample_step_ = 0;
};

}  // namespace partflow
