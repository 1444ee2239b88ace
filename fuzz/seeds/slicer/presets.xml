<?xml version="1.0" encoding="utf-8"?>
<MRML>
  <VolumeProperty selected="false" hideFromEditors="false" name="CT-Bone" gradientOpacity="4 0 1 255 1" userTags="" specularPower="10" scalarOpacity="8 -3024 0 -16.4458 0 641.385 0.715686 3071 0.705882" id="vtkMRMLVolumePropertyNode3" specular="0.2" shade="1" ambient="0.1" colorTransfer="16 -3024 0 0 0 -16.4458 0.729412 0.254902 0.301961 641.385 0.905882 0.815686 0.552941 3071 1 1 1" selectable="true" diffuse="0.9" interpolation="1"/>
  <VolumeProperty selected="false" hideFromEditors="false" name="MR-Default" gradientOpacity="4 0 1 255 1" userTags="" specularPower="1" scalarOpacity="12 0 0 20 0 40 0.15 120 0.3 220 0.375 1024 0.5" id="vtkMRMLVolumePropertyNode22" specular="0" shade="1" ambient="0.2" colorTransfer="24 0 0 0 0 20 0.168627 0 0 40 0.403922 0.145098 0.0784314 120 0.780392 0.607843 0.380392 220 0.847059 0.835294 0.788235 1024 1 1 1" selectable="true" diffuse="1" interpolation="1"/>
</MRML>
