<?xml version="1.0"?>
<!DOCTYPE spec PUBLIC "SPI Cue Specification Language" "http://localhost:8080/spcue/dtd/cjsl-1.12.dtd">
<!-- facerelight on OpenCue (not tested): frames 1-100 in chunks of 10, as
     `facerelight --farm:chunk=10 slurm --frames 1-100 plate.#.exr --decompose -o aov.#.exr`.
     #FRAMESPEC# is the chunk's frame list ("1-10", ..., "91-100"; with a stepped range such as
     1-100x2 it keeps the step). It is preferred to #FRAME_START#-#FRAME_END#, which can run past
     the last frame when the range is not a multiple of the chunk (OpenCue issue #1129).
     The paths are on the farm's shared storage. -->
<spec>
  <facility>local</facility>
  <show>myshow</show>
  <shot>sh010</shot>
  <user>artist</user>
  <job name="sh010_facerelight_decompose">
    <paused>false</paused>
    <maxretries>2</maxretries>
    <layers>
      <layer name="decompose" type="Render">
        <!-- one process per chunk: every frame of the chunk is attempted (skip-bad-frames), the
             process exits non-zero if any failed, and a retry redoes only the missing outputs
             (skip-existing) -->
        <cmd>/opt/facerelight/bin/facerelight --skip-bad-frames --skip-existing --frames #FRAMESPEC# /shows/myshow/sh010/plate/plate.#.exr --decompose -o /shows/myshow/sh010/aov/aov.#.exr</cmd>
        <range>1-100</range>
        <chunk>10</chunk>
        <cores>2</cores>
        <memory>2g</memory>
        <services>
          <service>shell</service>
        </services>
      </layer>
    </layers>
  </job>
  <depends/>
</spec>
