<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="RoadProfile" guid="{c15e0aea-8938-94b1-c749-54b12e5b1913}" description="Road height under the tyre: flat, the 20 mm / 10 rad/s half-sine bump, the bench cam (assumed eccentric) or an ISO 8608 random road" generationTool="vcm-adrc fmi_export 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="RoadProfile" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="RoadProfile" canHandleVariableCommunicationStepSize="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Messages of calls that return fmi2Error (always sent)"/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi2Warning or fmi2Discard"/>
    <Category name="logCalls" description="Every FMI function call with its arguments"/>
    <Category name="logAll" description="All categories above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="road_height" valueReference="0" description="road height xr at the current communication point" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="profile" valueReference="1" description="0 flat, 1 half-sine bump, 2 bench cam, 3 ISO 8608 random road" causality="parameter" variability="fixed">
      <Integer min="0" max="3" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="bump_height" valueReference="2" description="bump amplitude" causality="parameter" variability="fixed">
      <Real unit="m" start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="bump_frequency" valueReference="3" description="bump angular frequency: xr = bump_height*sin(bump_frequency*(t - bump_start)) for half a period" causality="parameter" variability="fixed">
      <Real unit="rad/s" start="10"/>
    </ScalarVariable>
    <ScalarVariable name="bump_start" valueReference="4" description="time the bump starts" causality="parameter" variability="fixed">
      <Real unit="s" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="cam_lift" valueReference="5" description="peak-to-peak lift of the (assumed eccentric) cam: xr = cam_lift/2*(1 - cos(2*pi*cam_speed/60*t))" causality="parameter" variability="fixed">
      <Real unit="m" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="cam_speed" valueReference="6" description="cam speed [rpm]" causality="parameter" variability="fixed">
      <Real start="50"/>
    </ScalarVariable>
    <ScalarVariable name="road_class" valueReference="7" description="ISO 8608 class: 0 = A (very good) ... 7 = H (very poor)" causality="parameter" variability="fixed">
      <Integer min="0" max="7" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="vehicle_speed" valueReference="8" description="vehicle speed over the random road" causality="parameter" variability="fixed">
      <Real unit="m/s" start="20"/>
    </ScalarVariable>
    <ScalarVariable name="seed" valueReference="9" description="seed of the random road&apos;s phases (same seed, same road)" causality="parameter" variability="fixed">
      <Integer min="0" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="harmonics" valueReference="10" description="number of harmonics summed for the random road" causality="parameter" variability="fixed">
      <Integer min="1" max="100000" start="200"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies="" dependenciesKind=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1" dependencies="" dependenciesKind=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
