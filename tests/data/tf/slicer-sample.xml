<?xml version="1.0" encoding="UTF-8"?>
<!-- qvr test presets in the layout of 3D Slicer's presets.xml (our own values) -->
<MRML version="Slicer4.4.0" userTags="">
  <VolumeProperty
    selected="false"
    name="qvr-test-bone"
    gradientOpacity="4 0 1 255 1"
    scalarOpacity="8 -1000 0 200 0 700 0.6 2000 0.9"
    colorTransfer="12 -1000 0.3 0.2 0.1 700 0.9 0.8 0.7 2000 1 1 1"
    effectiveRange="-1000 2000"
    shade="1" ambient="0.2" diffuse="0.8" specular="0.3" specularPower="20"
    interpolation="1"/>
  <VolumeProperty
    name="qvr-test-step"
    gradientOpacity="4 0 0 100 1"
    scalarOpacity="8 0 0 100 0 100 0.5 400 0.5"
    colorTransfer="8 0 1 0 0 400 0 0 1"/>
</MRML>
