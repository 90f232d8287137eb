// Atomic output folders, images and run statistics.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/tone_map.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace hrad {

/// Files of a run are written into a hidden staging folder beside the target
/// and moved into it by commit(): a run that fails or is interrupted leaves
/// the previous complete files, or none, never a half-written set.
class OutputDir {
  public:
    explicit OutputDir(std::filesystem::path target);
    ~OutputDir();  ///< removes the staging folder if commit() was not reached
    OutputDir(const OutputDir&) = delete;
    OutputDir& operator=(const OutputDir&) = delete;

    /// Path inside the staging folder for a file that will end up as target/name.
    std::filesystem::path file(const std::string& name);
    void commit();
    const std::filesystem::path& target() const { return target_; }

  private:
    std::filesystem::path target_, staging_;
    std::vector<std::string> names_;
    bool committed_ = false;
};

/// Write a file atomically (temporary name in the same folder, then rename).
void writeTextFile(const std::filesystem::path& path, const std::string& text);

/// Interrupts: after this call SIGINT, SIGTERM and SIGHUP are taken by a
/// watcher thread (sigwait, so no code runs in a signal handler). It removes
/// every staging folder and temporary file still registered (OutputDir,
/// writeTextFile), lets a commit() in progress finish first, and exits with
/// 128 + the signal number (130 for SIGINT, 143 for SIGTERM). Call it once at
/// the start of main, before any other thread exists: threads inherit the
/// blocked signal mask, so only the watcher receives these signals.
void installInterruptCleanup();

/// True once an interrupt was received; the watcher is about to end the
/// process. main() calls waitIfInterrupted() before it returns, so that an
/// error caused by the removal of the staging folder does not race the exit.
bool interruptReceived();
void waitIfInterrupted();

struct Image {
    int width = 0, height = 0;
    std::vector<Color> pixels;  ///< row-major, top row first, linear RGB
    Image() = default;
    Image(int w, int h) : width(w), height(h), pixels(std::size_t(w) * h, Color(0.0)) {}
    Color& at(int x, int y) { return pixels[std::size_t(y) * width + x]; }
    const Color& at(int x, int y) const { return pixels[std::size_t(y) * width + x]; }
};

/// Tone-mapped sRGB PNG: each pixel through `tm` (exposure, operator), then
/// the sRGB transfer function (IEC 61966-2-1), 8 bits.
void writePng(const std::filesystem::path& path, const Image& img, const ToneMapping& tm = {});
/// sRGB PNG of display-referred linear values in [0,1] (already tone-mapped).
void writeDisplayPng(const std::filesystem::path& path, const Image& display);
/// Header attributes of an EXR file, as (name, text) pairs.
using ImageAttributes = std::vector<std::pair<std::string, std::string>>;
/// Linear HDR OpenEXR (half float RGB), with `attributes` as string
/// attributes of its header (shown by `exrheader`).
void writeExr(const std::filesystem::path& path, const Image& img,
              const ImageAttributes& attributes = {});
/// Linear HDR portable float map.
void writePfm(const std::filesystem::path& path, const Image& img);
Image readPfm(const std::filesystem::path& path);
/// Linear RGB of an OpenEXR file (its data window; alpha is dropped).
Image readExr(const std::filesystem::path& path);
/// readExr or readPfm by the extension (.exr, .pfm); an Error for any other.
Image readImage(const std::filesystem::path& path);

/// Peak resident memory of this process in bytes (getrusage).
std::size_t peakMemoryBytes();

/// Wall-clock phase timings, reported in stats.json.
class PhaseTimer {
  public:
    void start(const std::string& phase);
    void stop();
    nlohmann::json toJson() const;
    double seconds(const std::string& phase) const;

  private:
    std::vector<std::pair<std::string, double>> phases_;
    std::string current_;
    std::chrono::steady_clock::time_point t0_;
};

}  // namespace hrad
