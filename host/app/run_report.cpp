#include "host/app/run_report.hpp"

#include "host/app/image_files.hpp"

#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>

namespace ge::app {

namespace {

double us(core::Nanos ns) {
  return static_cast<double>(ns) / 1000.0;
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          o += buf;
        } else {
          o += c;
        }
    }
  }
  return o;
}

}  // namespace

RunReport make_report(const RobotConfig& config, const PerceptionPipeline& p, double wall_s) {
  RunReport r;
  r.robot = summary(config);
  r.wall_s = wall_s;
  r.captured = p.capture().captured();
  r.processed = p.sink().frames();
  const pipeline::CaptureCounters& c = p.capture().counters();
  r.displaced = c.displaced;
  r.pool_empty = c.pool_empty;
  r.device_gaps = c.device_gaps;
  r.device_errors = c.device_errors;
  r.rejected = p.preprocess().rejected_frames();
  r.e2e_median_ns = p.sink().end_to_end().quantile(0.5);
  r.e2e_p99_ns = p.sink().end_to_end().quantile(0.99);
  for (const core::Stage* s : p.runner().stages())
    r.stages.push_back({s->name(), s->stats().snapshot()});
  for (const core::ThreadSetupReport& t : p.runner().thread_reports()) {
    std::string note = t.name + ": " + (t.realtime ? "SCHED_FIFO" : "normal priority");
    if (t.pinned) note += ", pinned";
    r.thread_notes.push_back(note);
  }
  return r;
}

void print_report(const RunReport& r, std::FILE* out) {
  std::fprintf(out, "robot: %s\n", r.robot.c_str());
  const double fps = r.wall_s > 0 ? static_cast<double>(r.processed) / r.wall_s : 0.0;
  std::fprintf(out, "frames: %llu captured, %llu processed in %.2f s (%.1f frames/s)\n",
               static_cast<unsigned long long>(r.captured),
               static_cast<unsigned long long>(r.processed), r.wall_s, fps);
  std::fprintf(out, "end-to-end latency (capture stamp to sink): median %.1f us, p99 %.1f us\n",
               us(r.e2e_median_ns), us(r.e2e_p99_ns));
  std::fprintf(out, "\n%-12s %8s %7s %7s %10s %10s %10s %10s\n", "stage", "frames", "drops",
               "errors", "min us", "median us", "p99 us", "max us");
  for (const StageLine& s : r.stages) {
    std::fprintf(out, "%-12s %8llu %7llu %7llu %10.1f %10.1f %10.1f %10.1f\n", s.name.c_str(),
                 static_cast<unsigned long long>(s.stats.frames),
                 static_cast<unsigned long long>(s.stats.drops),
                 static_cast<unsigned long long>(s.stats.errors), us(s.stats.min_ns),
                 us(s.stats.median_ns), us(s.stats.p99_ns), us(s.stats.max_ns));
  }
  if (r.displaced > 0) {
    std::fprintf(out,
                 "\n%llu frames were replaced by fresher ones before processing (the capture "
                 "hand-off keeps only the newest frame).\n",
                 static_cast<unsigned long long>(r.displaced));
  }
  if (r.pool_empty > 0) {
    std::fprintf(out, "the frame pool ran empty %llu times: raise pipeline.frame_pool.\n",
                 static_cast<unsigned long long>(r.pool_empty));
  }
  if (r.device_errors > 0) {
    std::fprintf(out, "the camera reported %llu errors.\n",
                 static_cast<unsigned long long>(r.device_errors));
  }
  if (r.rejected > 0) {
    std::fprintf(out, "%llu frames had the wrong size or format and were skipped.\n",
                 static_cast<unsigned long long>(r.rejected));
  }
  for (const std::string& n : r.thread_notes) std::fprintf(out, "thread %s\n", n.c_str());
}

void write_report_json(const RunReport& r, const std::string& path) {
  std::ostringstream j;
  j.precision(6);
  j << "{\n  \"robot\": \"" << json_escape(r.robot) << "\",\n"
    << "  \"wall_s\": " << r.wall_s << ",\n"
    << "  \"frames\": {\"captured\": " << r.captured << ", \"processed\": " << r.processed
    << ", \"displaced\": " << r.displaced << ", \"pool_empty\": " << r.pool_empty
    << ", \"device_gaps\": " << r.device_gaps << ", \"device_errors\": " << r.device_errors
    << ", \"rejected\": " << r.rejected << "},\n"
    << "  \"end_to_end_us\": {\"median\": " << us(r.e2e_median_ns)
    << ", \"p99\": " << us(r.e2e_p99_ns) << "},\n  \"timing\": {\n";
  for (std::size_t i = 0; i < r.stages.size(); ++i) {
    const StageLine& s = r.stages[i];
    j << "    \"" << json_escape(s.name) << "\": {\"frames\": " << s.stats.frames
      << ", \"drops\": " << s.stats.drops << ", \"errors\": " << s.stats.errors
      << ", \"min_us\": " << us(s.stats.min_ns) << ", \"median_us\": " << us(s.stats.median_ns)
      << ", \"p99_us\": " << us(s.stats.p99_ns) << ", \"max_us\": " << us(s.stats.max_ns) << "}"
      << (i + 1 < r.stages.size() ? ",\n" : "\n");
  }
  j << "  }\n}\n";
  std::ofstream f(path);
  f << j.str();
  if (!f) throw std::runtime_error("cannot write " + path + ": check that the folder is writable");
}

namespace {

cv::Mat frame_bgr(const pipeline::FrameRecord& frame) {
  using Plane = pipeline::FrameRecord::Plane;
  const vision::ConstPlaneView r = frame.plane(Plane::kR);
  const vision::ConstPlaneView g = frame.plane(Plane::kG);
  const vision::ConstPlaneView b = frame.plane(Plane::kB);
  cv::Mat bgr(frame.working_height(), frame.working_width(), CV_8UC3);
  for (int y = 0; y < bgr.rows; ++y) {
    auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) row[x] = cv::Vec3b(b.row(y)[x], g.row(y)[x], r.row(y)[x]);
  }
  return bgr;
}

void write_png(const cv::Mat& img, const std::string& path) {
  if (!cv::imwrite(path, img)) {
    throw std::runtime_error("cannot write " + path + ": check that the folder is writable");
  }
}

}  // namespace

void write_frame_png(const pipeline::FrameRecord& frame, const std::string& path) {
  write_png(frame_bgr(frame), path);
}

void write_floor_overlay_png(const pipeline::FrameRecord& frame, const std::string& path) {
  const vision::ConstPlaneView m = frame.floor_mask();
  // A header over the record's plane; floor_overlay only reads it.
  const cv::Mat mask(m.height, m.width, CV_8U, const_cast<std::uint8_t*>(m.data),
                     static_cast<std::size_t>(m.stride));
  write_png(floor_overlay(frame_bgr(frame), mask), path);
}

}  // namespace ge::app
