<?xml version="1.0"?>
<!-- Defect: a robot without links. -->
<robot name="fourbar">

</robot>
