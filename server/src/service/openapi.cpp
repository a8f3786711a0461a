// GET /api/openapi.json: the OpenAPI 3 description of the REST endpoints (docs/server.md has the prose).
#include "api.hpp"

namespace jetsim::service {

namespace {

constexpr const char* kOpenApi = R"json({
  "openapi": "3.0.3",
  "info": {
    "title": "jetsim simulation service",
    "version": "1",
    "description": "A simulated jet-powered humanoid and its fault-tolerant flight controller. Telemetry is also streamed over the WebSocket at /ws and, in the Foxglove WebSocket protocol, at /foxglove (see docs/server.md). Every error is {error: {code, message, field}}. When the server has a token, POST endpoints need 'Authorization: Bearer TOKEN'. Any request from a web page of another origin gets 403 origin_not_allowed, and on loopback any request whose Host is not a loopback name 403 host_not_allowed (unless allowed by --allow-origin, --allow-host; docs/server.md Security). Over --max-connections a connection gets 503 too_many_connections."
  },
  "components": {
    "securitySchemes": {"bearer": {"type": "http", "scheme": "bearer"}},
    "schemas": {
      "Error": {"type": "object", "required": ["error"], "properties": {"error": {"type": "object",
        "required": ["code", "message", "field"], "properties": {"code": {"type": "string"},
        "message": {"type": "string"}, "field": {"type": "string", "description": "JSON key path of the offending value, empty when the whole request is at fault"}}}}},
      "Speed": {"oneOf": [{"type": "number", "minimum": 0.01, "maximum": 1000}, {"type": "string", "enum": ["max"]}]},
      "Health": {"type": "object", "required": ["status", "sim_time_s", "running", "speed"], "properties": {
        "status": {"type": "string", "enum": ["ok"]}, "sim_time_s": {"type": "number"}, "running": {"type": "boolean"},
        "speed": {"$ref": "#/components/schemas/Speed"}, "paused": {"type": "boolean"}, "finished": {"type": "boolean"},
        "survived": {"type": "boolean", "nullable": true}, "failure_reason": {"type": "string", "nullable": true},
        "run_id": {"type": "integer"}, "scenario": {"type": "string"}, "steps": {"type": "integer"},
        "ws_clients": {"type": "integer"}, "ws_frames_sent": {"type": "integer"}, "ws_frames_dropped": {"type": "integer"},
        "ws_closed_stalled": {"type": "integer"}, "http_requests": {"type": "integer"},
        "render": {"type": "boolean", "description": "live rendering is on (false with jetsim serve --no-render)"},
        "render_stats": {"type": "object", "nullable": true, "description": "null when rendering is off", "properties": {
          "streams": {"type": "integer"}, "published": {"type": "integer"}, "skipped": {"type": "integer"},
          "stream_frames": {"type": "integer"}, "on_demand": {"type": "integer"}, "last_render_ms": {"type": "number"},
          "last_encode_ms": {"type": "number"}, "renderer": {"type": "string"}}},
        "mjpeg_parts_sent": {"type": "integer"}, "mjpeg_parts_skipped": {"type": "integer"}}},
      "Telemetry": {"type": "object", "description": "Same message as the WebSocket's telemetry frames (type telemetry, version 1).",
        "required": ["type", "version", "seq", "t_s", "jets"], "properties": {
        "type": {"type": "string", "enum": ["telemetry"]}, "version": {"type": "integer"}, "seq": {"type": "integer"},
        "run_id": {"type": "integer"}, "scenario": {"type": "string"}, "t_s": {"type": "number"},
        "wall_unix_us": {"type": "integer"}, "speed": {"$ref": "#/components/schemas/Speed"},
        "paused": {"type": "boolean"}, "finished": {"type": "boolean"},
        "jets": {"type": "array", "items": {"type": "object", "properties": {"name": {"type": "string"},
          "thrust_N": {"type": "number"}, "thrust_true_N": {"type": "number", "nullable": true},
          "thrust_rate_cmd_Nps": {"type": "number"}, "rpm_meas": {"type": "number"}, "rpm_ref": {"type": "number"},
          "window_mean_rpm": {"type": "number"}, "status": {"type": "integer", "enum": [0, 1, 2, 3, 4, 5]}}}},
        "errors": {"type": "object", "properties": {"linear_momentum": {"type": "number"}, "angular_momentum": {"type": "number"},
          "joint_rad": {"type": "number"}, "com_m": {"type": "number"}, "attitude_deg": {"type": "number"}}},
        "com_m": {"type": "array", "items": {"type": "number"}}, "com_ref_m": {"type": "array", "items": {"type": "number"}},
        "rpy_deg": {"type": "array", "items": {"type": "number"}}, "rpy_ref_deg": {"type": "array", "items": {"type": "number"}},
        "base_position_m": {"type": "array", "items": {"type": "number", "nullable": true}},
        "joint_positions_rad": {"type": "array", "items": {"type": "number"}},
        "joint_references_rad": {"type": "array", "items": {"type": "number"}},
        "weight_momentum": {"type": "number"},
        "qp": {"type": "object", "properties": {"status": {"type": "integer"}, "iterations": {"type": "integer"}, "solve_us": {"type": "number"}}},
        "controller_step_us": {"type": "number"}}},
      "Run": {"type": "object", "properties": {"run_id": {"type": "integer"}, "run_dir": {"type": "string"},
        "scenario": {"type": "string"}, "source": {"type": "string"}, "duration_s": {"type": "number"},
        "control_hz": {"type": "number"}, "jets": {"type": "array", "items": {"type": "object"}},
        "joints": {"type": "array", "items": {"type": "string"}}}},
      "FaultRequest": {"type": "object", "required": ["jet", "kind"], "additionalProperties": false, "properties": {
        "jet": {"oneOf": [{"type": "string", "description": "jet name"}, {"type": "integer", "minimum": 0, "description": "0-based index"}]},
        "kind": {"type": "string", "enum": ["shutdown", "partial", "stuck", "rpm_sensor", "clear"]},
        "fraction": {"type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 1, "description": "partial only (required there)"},
        "rpm_mode": {"type": "string", "enum": ["freeze", "zero"], "description": "rpm_sensor only"},
        "at_s": {"type": "number", "minimum": 0, "description": "absolute simulation time; omitted = the next physics step"}}},
      "SimRequest": {"type": "object", "additionalProperties": false, "properties": {
        "action": {"type": "string", "enum": ["pause", "resume", "step", "reset"]},
        "steps": {"type": "integer", "minimum": 1, "maximum": 100000, "description": "step only (default 1)"},
        "speed": {"$ref": "#/components/schemas/Speed"}}},
      "TrajectoryRequest": {"oneOf": [
        {"type": "object", "required": ["maneuver"], "additionalProperties": false, "properties": {
          "maneuver": {"type": "string", "enum": ["up", "down", "forward", "backward", "left", "right", "yaw_left", "yaw_right", "hover", "takeoff", "land"]},
          "duration_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 3600, "description": "required except for hover"}}},
        {"type": "object", "required": ["waypoints"], "additionalProperties": false, "properties": {
          "waypoints": {"type": "array", "minItems": 1, "maxItems": 63, "items": {"type": "object", "required": ["t_s", "com_m"],
            "additionalProperties": false, "properties": {"t_s": {"type": "number", "description": "seconds from now, increasing"},
            "com_m": {"type": "array", "minItems": 3, "maxItems": 3, "items": {"type": "number"}},
            "yaw_deg": {"type": "number"}}}}}}]},
      "SessionRequest": {"type": "object", "required": ["scenario"], "additionalProperties": false, "properties": {
        "scenario": {"oneOf": [{"type": "string", "description": "a name from GET /api/scenarios"}, {"type": "object", "description": "an inline scenario (the scenario file format)"}]}}}
    },
    "responses": {
      "BadRequest": {"description": "invalid input", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Error"}}}},
      "Unauthorized": {"description": "token missing or wrong", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Error"}}}},
      "Conflict": {"description": "the run is over", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Error"}}}},
      "TooLarge": {"description": "body over 64 KiB", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Error"}}}},
      "RenderUnavailable": {"description": "rendering is off (render_off), too many streams (too_many_streams) or frame requests waiting (busy)", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Error"}}}}
    },
    "parameters": {
      "FrameWidth": {"name": "width", "in": "query", "required": false, "schema": {"type": "integer", "minimum": 16, "maximum": 1920, "default": 640}},
      "FrameHeight": {"name": "height", "in": "query", "required": false, "schema": {"type": "integer", "minimum": 16, "maximum": 1080, "default": 480}},
      "FrameCamera": {"name": "camera", "in": "query", "required": false, "schema": {"type": "string", "default": "chase",
        "pattern": "^(front|side|top|chase|orbit:-?[0-9.]+,-?[0-9.]+(,[0-9.]+)?)$"},
        "description": "front, side, top, chase (placed relative to the robot's heading) or orbit:AZ,EL[,DIST] (degrees from +x towards +y, elevation in [-89, 89], distance 0.2-100 m, default 3)"}
    }
  },
  "paths": {
    "/api/health": {"get": {"summary": "Server and simulation status", "responses": {"200": {"description": "status",
      "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Health"}}}}}}},
    "/api/state": {"get": {"summary": "The latest telemetry frame", "responses": {"200": {"description": "frame",
      "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Telemetry"}}}}}}},
    "/api/scenarios": {"get": {"summary": "Named scenarios (the *.json files of the scenarios directory)", "responses": {"200": {"description": "list",
      "content": {"application/json": {"schema": {"type": "object", "properties": {"current": {"type": "string"},
      "scenarios": {"type": "array", "items": {"type": "object", "properties": {"name": {"type": "string"}, "description": {"type": "string"},
      "duration_s": {"type": "number"}, "faults": {"type": "integer"}}}}}}}}}}}},
    "/api/session": {
      "get": {"summary": "The current run", "responses": {"200": {"description": "run", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Run"}}}}}},
      "post": {"summary": "Load a scenario (by name or inline) and start a new run", "security": [{"bearer": []}],
        "requestBody": {"required": true, "content": {"application/json": {"schema": {"$ref": "#/components/schemas/SessionRequest"}}}},
        "responses": {"200": {"description": "the new run", "content": {"application/json": {"schema": {"type": "object",
          "properties": {"id": {"type": "integer"}, "run": {"$ref": "#/components/schemas/Run"}}}}}},
          "400": {"$ref": "#/components/responses/BadRequest"}, "401": {"$ref": "#/components/responses/Unauthorized"},
          "403": {"description": "the scenario names a file outside the data roots (path_not_allowed; field: its key path, e.g. scenario.robot.urdf)", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Error"}}}},
          "404": {"description": "unknown scenario name", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Error"}}}},
          "413": {"$ref": "#/components/responses/TooLarge"}}}},
    "/api/sim": {"post": {"summary": "Pause, resume, single-step, reset, change speed", "security": [{"bearer": []}],
      "requestBody": {"required": true, "content": {"application/json": {"schema": {"$ref": "#/components/schemas/SimRequest"}}}},
      "responses": {"200": {"description": "applied (step: after the steps ran)", "content": {"application/json": {"schema": {"type": "object",
        "properties": {"id": {"type": "integer"}, "action": {"type": "string"}, "sim_time_s": {"type": "number"}, "paused": {"type": "boolean"},
        "running": {"type": "boolean"}, "speed": {"$ref": "#/components/schemas/Speed"}, "run_id": {"type": "integer"}}}}}},
        "400": {"$ref": "#/components/responses/BadRequest"}, "401": {"$ref": "#/components/responses/Unauthorized"},
        "409": {"$ref": "#/components/responses/Conflict"}}}},
    "/api/jets": {"get": {"summary": "Jets: names, limits, current thrust, detector status", "responses": {"200": {"description": "jets",
      "content": {"application/json": {"schema": {"type": "object", "properties": {"t_s": {"type": "number"}, "run_id": {"type": "integer"},
      "jets": {"type": "array", "items": {"type": "object", "properties": {"index": {"type": "integer"}, "name": {"type": "string"},
      "engine": {"type": "string"}, "max_thrust_N": {"type": "number"}, "max_thrust_rate_Nps": {"type": "number"},
      "thrust_N": {"type": "number"}, "thrust_rate_cmd_Nps": {"type": "number"}, "rpm_meas": {"type": "number"}, "rpm_ref": {"type": "number"},
      "window_mean_rpm": {"type": "number"}, "status": {"type": "integer"}, "status_name": {"type": "string", "enum": ["healthy", "fault", "off", "sensor_fault", "degraded", "stuck"]}}}}}}}}}}}},
    "/api/faults": {
      "get": {"summary": "Injected faults of the current run and what the detector said (with latencies)", "responses": {"200": {"description": "timeline",
        "content": {"application/json": {"schema": {"type": "object", "properties": {"run_id": {"type": "integer"},
        "faults": {"type": "array", "items": {"type": "object", "properties": {"id": {"type": "integer"}, "source": {"type": "string", "enum": ["api", "scenario"]},
          "jet": {"type": "integer"}, "jet_name": {"type": "string"}, "kind": {"type": "string"},
          "state": {"type": "string", "enum": ["scheduled", "pending", "applied", "dropped"]}, "at_s": {"type": "number", "nullable": true},
          "applied_t_s": {"type": "number", "nullable": true}, "apply_latency_ms": {"type": "number", "nullable": true},
          "detection": {"type": "object", "properties": {"status1_t_s": {"type": "number", "nullable": true}, "status2_t_s": {"type": "number", "nullable": true},
            "latency_status1_s": {"type": "number", "nullable": true}, "latency_status2_s": {"type": "number", "nullable": true}}}}}},
        "detector": {"type": "array", "items": {"type": "object", "properties": {"t_s": {"type": "number"}, "jet": {"type": "integer"},
          "jet_name": {"type": "string"}, "status": {"type": "integer"}, "previous": {"type": "integer"}}}}}}}}}}},
      "post": {"summary": "Inject a fault (at the next physics step or at at_s)", "security": [{"bearer": []}],
        "requestBody": {"required": true, "content": {"application/json": {"schema": {"$ref": "#/components/schemas/FaultRequest"}}}},
        "responses": {"201": {"description": "queued; the id names the event", "content": {"application/json": {"schema": {"type": "object",
          "properties": {"id": {"type": "integer"}, "jet": {"type": "integer"}, "jet_name": {"type": "string"}, "kind": {"type": "string"},
          "state": {"type": "string", "enum": ["queued", "scheduled"]}, "at_s": {"type": "number", "nullable": true}, "run_id": {"type": "integer"}}}}}},
          "400": {"$ref": "#/components/responses/BadRequest"}, "401": {"$ref": "#/components/responses/Unauthorized"},
          "404": {"description": "unknown jet", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Error"}}}},
          "409": {"$ref": "#/components/responses/Conflict"}, "413": {"$ref": "#/components/responses/TooLarge"}}}},
    "/api/trajectory": {"post": {"summary": "Fly a maneuver for a duration, or follow CoM/yaw waypoints", "security": [{"bearer": []}],
      "requestBody": {"required": true, "content": {"application/json": {"schema": {"$ref": "#/components/schemas/TrajectoryRequest"}}}},
      "responses": {"202": {"description": "queued for the next control step", "content": {"application/json": {"schema": {"type": "object",
        "properties": {"id": {"type": "integer"}, "maneuver": {"type": "string"}, "duration_s": {"type": "number"}, "waypoints": {"type": "integer"}}}}}},
        "400": {"$ref": "#/components/responses/BadRequest"}, "401": {"$ref": "#/components/responses/Unauthorized"},
        "409": {"$ref": "#/components/responses/Conflict"}}}},
    "/api/runs/current/log.csv": {"get": {"summary": "The current run's log (same columns as jetsim run), up to its last complete row",
      "responses": {"200": {"description": "CSV", "content": {"text/csv": {"schema": {"type": "string"}}}}}}},
    "/api/runs/current/summary.json": {"get": {"summary": "The current run's summary (rewritten every second while the run goes on; final when it ends)",
      "responses": {"200": {"description": "summary (the jetsim run format)", "content": {"application/json": {"schema": {"type": "object"}}}},
        "404": {"description": "not written yet", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Error"}}}}}}},
    "/api/runs/current/history": {"get": {"summary": "The current (or last) run's plotted values over its last seconds, for a page opened late (at most 2000 rows, evenly thinned; docs/server.md History)",
      "parameters": [{"name": "seconds", "in": "query", "schema": {"type": "number", "exclusiveMinimum": 0, "maximum": 60, "default": 30}}],
      "responses": {"200": {"description": "run_id, jets, columns, t_s and rows (one array of values per row, in the order of columns)", "content": {"application/json": {"schema": {"type": "object",
        "properties": {"run_id": {"type": "integer"}, "jets": {"type": "integer"}, "columns": {"type": "array", "items": {"type": "string"}},
          "t_s": {"type": "array", "items": {"type": "number"}}, "rows": {"type": "array", "items": {"type": "array"}}}}}}},
        "400": {"$ref": "#/components/responses/BadRequest"}}}},
    "/api/frame.png": {"get": {"summary": "The newest telemetry frame rendered on demand (PNG)",
      "parameters": [{"$ref": "#/components/parameters/FrameWidth"}, {"$ref": "#/components/parameters/FrameHeight"}, {"$ref": "#/components/parameters/FrameCamera"}],
      "responses": {"200": {"description": "image", "content": {"image/png": {"schema": {"type": "string", "format": "binary"}}}},
        "400": {"$ref": "#/components/responses/BadRequest"}, "503": {"$ref": "#/components/responses/RenderUnavailable"}}}},
    "/api/frame.jpg": {"get": {"summary": "The newest telemetry frame rendered on demand (JPEG)",
      "parameters": [{"$ref": "#/components/parameters/FrameWidth"}, {"$ref": "#/components/parameters/FrameHeight"}, {"$ref": "#/components/parameters/FrameCamera"}],
      "responses": {"200": {"description": "image", "content": {"image/jpeg": {"schema": {"type": "string", "format": "binary"}}}},
        "400": {"$ref": "#/components/responses/BadRequest"}, "503": {"$ref": "#/components/responses/RenderUnavailable"}}}},
    "/api/stream.mjpg": {"get": {"summary": "Live view: multipart MJPEG, one 640x480 chase-camera JPEG part per new frame (up to 20 per second; the last one again every second while paused); ends when the client closes. Show it with <img src=\"/api/stream.mjpg\">",
      "responses": {"200": {"description": "endless multipart body, boundary jetsimframe; each part has Content-Type image/jpeg, Content-Length, X-Sim-Time and X-Frame-Sequence",
        "content": {"multipart/x-mixed-replace": {"schema": {"type": "string", "format": "binary"}}}},
        "503": {"$ref": "#/components/responses/RenderUnavailable"}}}},
    "/api/robot.urdf": {"get": {"summary": "The current run's robot description (the scenario's URDF file), for a viewer's URDF layer next to the Foxglove WebSocket at /foxglove (docs/server.md Foxglove WebSocket)",
      "responses": {"200": {"description": "URDF", "content": {"application/xml": {"schema": {"type": "string"}}}},
        "404": {"description": "the file cannot be read", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Error"}}}}}}},
    "/api/openapi.json": {"get": {"summary": "This document", "responses": {"200": {"description": "OpenAPI 3", "content": {"application/json": {"schema": {"type": "object"}}}}}}}
  }
})json";

}  // namespace

const nlohmann::json& Api::openApi() {
  static const nlohmann::json doc = nlohmann::json::parse(kOpenApi);
  return doc;
}

}  // namespace jetsim::service
