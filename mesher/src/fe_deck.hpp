// The neutral in-memory FE shell deck that every FE-mesh reader (LS-DYNA keyword, Abaqus .inp,
// Nastran bulk data, gmsh .msh) produces, and the model builder that turns it into particles,
// cells, components and sets without meshing (mesher/src/fe_mesh.cpp, docs/mesher.md).
//
// Numbers are in the deck's own units; the builder converts them with the scene's `units`.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "shiprk/mesher.hpp"
#include "shiprk/model.hpp"
#include "shiprk/scene.hpp"

namespace shiprk::mesher {

struct FeNode {
  long id = 0;
  Vec3 x{0, 0, 0};
};

/// A 3- or 4-node shell element; nodes are deck node ids.
struct FeShell {
  long id = 0;
  long part = 0;  ///< part (LS-DYNA PID, Nastran PID, Abaqus section index, gmsh group)
  std::array<long, 4> nodes{0, 0, 0, 0};
  int count = 4;  ///< 3 or 4
  int line = 0;   ///< deck line, for messages
  std::string file;
  std::string card;  ///< the card that defines it (*ELEMENT_SHELL, CQUAD4, ...)
};

struct FeMaterial {
  std::string name;        ///< MID_<id> or the deck's material name
  double density = 0.0;    ///< deck units
  double youngs = 0.0;     ///< deck units
  double poisson = 0.0;    ///<
  double yield = 0.0;      ///< 0: elastic
  double tangent = 0.0;    ///< tangent modulus E_t after yield (deck units); 0: perfectly plastic
  double kinematic = 0.0;  ///< share of kinematic hardening β' ∈ [0, 1] (MAT_003: 1 − β)
  int line = 0;
  std::string file;
};

struct FePart {
  std::string name;        ///< component suffix: the deck's name, or part_<id>
  double thickness = 0.0;  ///< deck units; 0: none in the deck
  std::string material;    ///< key into FeDeck::materials; empty: none in the deck
  int line = 0;
  std::string file;
};

struct FeDeck {
  std::string file;  ///< the deck's path, for messages
  std::vector<FeNode> nodes;
  std::vector<FeShell> shells;
  std::map<long, FePart> parts;
  std::map<std::string, FeMaterial> materials;
  std::map<std::string, std::vector<long>> nodeSets;     ///< name → node ids
  std::map<std::string, std::vector<long>> elementSets;  ///< name → element ids
  /// Boundary conditions and loads the deck gives, which the import does not apply.
  std::vector<std::string> ignored;
  /// Cards and element types skipped (beams, solids, contact, ...), with counts.
  std::map<std::string, int> skipped;
};

FeDeck readDynaDeck(const std::string& path);
FeDeck readAbaqusDeck(const std::string& path);
FeDeck readNastranDeck(const std::string& path);
/// gmsh .msh through gmsh's own reader (a gmsh session must be open).
FeDeck readGmshDeck(const std::string& path);

/// The format of a deck from the scene's `format` or the file's extension: "dyna", "abaqus",
/// "nastran" or "gmsh". Throws naming the scene entry when neither tells.
std::string feFormatOf(const GeometrySpec& g, const std::string& path);

/// Reads the deck of an fe_mesh entry (format and path resolved).
FeDeck readFeDeck(const GeometrySpec& g, const std::string& path);

/// Unit system of a deck: factors from deck units to SI.
struct FeUnits {
  double length = 1.0, stress = 1.0, density = 1.0;
};
FeUnits feUnits(const GeometrySpec& g);

/// True when the scene's geometry is FE meshes (every entry of type fe_mesh).
bool isFeScene(const Scene& scene);
/// Builds the particle model of a scene whose geometry is FE meshes (isFeScene).
ParticleModel buildFeModel(const Scene& scene, MeshReport& report);
/// The mesh estimate of such a scene: its node count and area.
MeshEstimate estimateFeMesh(const Scene& scene);

// --- helpers shared by the hand-written readers ---------------------------------------------

/// One line of a deck with its origin.
struct DeckLine {
  std::string text;
  int line = 0;
  std::string file;
};

/// Reads a text file into lines (CR stripped). Throws shiprk::Error naming `from` (the file and
/// line that include it) when it cannot be opened.
std::vector<DeckLine> readDeckLines(const std::string& path, const std::string& fromFile = "",
                                    int fromLine = 0);

std::string upper(std::string s);
std::string trim(const std::string& s);
/// Parses a number of a deck field: Fortran forms too (1.5D3, 1.5-3 as in Nastran, 1.e5).
/// Returns false when the field is not a number.
bool parseDeckNumber(const std::string& field, double& value);
/// Splits a line at commas (free format), trimming each field.
std::vector<std::string> splitCommas(const std::string& s);
/// Fixed-width fields of `width` columns, trimmed.
std::vector<std::string> splitFixed(const std::string& s, int width, int count);

/// Throws the reader's error FILE:LINE: CARD: what.
[[noreturn]] void deckError(const DeckLine& l, const std::string& card, const std::string& what);

}  // namespace shiprk::mesher
