<?xml version="1.0"?>
<!-- defect (hostile): an external entity that would read a local file into the link name -->
<!DOCTYPE robot [ <!ENTITY secret SYSTEM "file:///etc/hostname"> ]>
<robot name="r">
  <link name="&secret;"/>
</robot>
